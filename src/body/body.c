/* The body object: options (-output_nodes, -invariants, -invariants_mass), what the exports ask
   of it, the views of its results. */
#include "flexcms/private/bodyimpl.h"

PetscErrorCode CmsBodyModelGet(CmsModel model, CmsBodyModel *bm)
{
  PetscFunctionBeginUser;
  bm->model = model;
  PetscCall(CmsModelGetComm(model, &bm->comm));
  PetscCall(CmsModelGetNodes(model, &bm->nodes));
  PetscCall(CmsModelGetEquations(model, &bm->eqs));
  PetscCall(CmsModelGetElements(model, &bm->el));
  PetscCall(CmsModelGetParts(model, &bm->parts));
  PetscCall(CmsModelGetInfo(model, &bm->info));
  PetscCall(CmsModelGetOperators(model, &bm->K, &bm->M));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyCreate(MPI_Comm comm, CmsBody *body)
{
  CmsBody b;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&b));
  b->comm = comm;
  PetscCall(PetscStrncpy(b->inv_opts.selection, "full", sizeof(b->inv_opts.selection)));
  for (PetscInt i = 1; i <= 9; i++) b->inv_opts.want[i] = PETSC_TRUE;
  b->mass_warn = 0.8;
  b->flex_warn = 0.95;
  *body = b;
  PetscFunctionReturn(0);
}

/* The next comma-separated name of list after *pos (copied to name); false at the end. */
static PetscBool NextName(const char list[], size_t *pos, char name[CMS_NAME_LEN])
{
  size_t i = *pos, n = 0;

  while (list[i] == ',' || list[i] == ' ') i++;
  if (!list[i]) return PETSC_FALSE;
  while (list[i] && list[i] != ',' && n + 1 < CMS_NAME_LEN) name[n++] = list[i++];
  while (n && name[n - 1] == ' ') n--;
  name[n] = 0;
  while (list[i] && list[i] != ',') i++;
  *pos = i;
  return PETSC_TRUE;
}

PetscErrorCode CmsBodySetFromOptions(CmsBody body)
{
  PetscBool set;

  PetscFunctionBeginUser;
  PetscOptionsBegin(body->comm, NULL, "flexcms output selection", NULL);
  PetscCall(PetscOptionsString("-output_nodes", "Write mesh, DOFs and mode shapes only for the nodes of these physical groups (plus attachment and boundary nodes): group,...", NULL, body->groups, body->groups, sizeof(body->groups), &set));
  PetscOptionsEnd();
  {
    char   name[CMS_NAME_LEN];
    size_t pos = 0;
    PetscCheck(!set || NextName(body->groups, &pos, name), body->comm, PETSC_ERR_USER_INPUT, "-output_nodes needs physical group names: -output_nodes group,...");
  }
  PetscCall(CmsBodyInvariantsSetFromOptions(body));
  PetscCall(CmsBodyParticipationSetFromOptions(body));
  PetscCall(CmsBodyStressSetFromOptions(body));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodySetTopology(CmsBody body, PetscBool flg)
{
  PetscFunctionBeginUser;
  body->topology = flg;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodySetUpModel(CmsBody body, CmsModel model)
{
  PetscFunctionBeginUser;
  PetscCall(CmsModelSetKeepGroups(model, "-output_nodes", body->groups));
  PetscCall(CmsBodyCheckModel(body, model));
  PetscCall(CmsBodyStressCheckModel(body, model));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyGetNodes(CmsBody body, CmsBodyNodes *nodes)
{
  PetscFunctionBeginUser;
  PetscCheck(body->nodes_done, body->comm, PETSC_ERR_ORDER, "call CmsBodyComputeNodes() first");
  *nodes = body->nodes;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyGetInvariants(CmsBody body, CmsBodyInvariants *inv)
{
  PetscFunctionBeginUser;
  *inv = body->inv;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyDestroy(CmsBody *body)
{
  PetscFunctionBeginUser;
  if (!*body) PetscFunctionReturn(0);
  PetscCall(CmsBodyNodesReset(*body));
  PetscCall(CmsBodyInvariantsReset(*body));
  PetscCall(CmsBodyParticipationReset(*body));
  PetscCall(CmsBodyStressReset(*body));
  PetscCall(PetscFree(*body));
  PetscFunctionReturn(0);
}
