/* DOF map: supports (-fix group[:components]) and interfaces (-interface group,...) turned into
   equation numbers and boundary flags, on the rank that holds the mesh. */
#include "flexcms.h"

static const char *const comp_names[CMS_MAX_COMP] = {"x", "y", "z", "rx", "ry", "rz"};

/* "group" fixes every component, "group:yz" only uy and uz, "group:rx" a rotation. */
PetscErrorCode CmsModelParseSupports(CmsModel model, PetscInt n, char *specs[])
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(model->supports));
  PetscCall(PetscCalloc1(n, &model->supports));
  model->nsupports = n;
  for (PetscInt i = 0; i < n; i++) {
    CmsSupport *s     = &model->supports[i];
    char       *colon = strchr(specs[i], ':');

    if (colon) *colon = 0;
    PetscCall(PetscStrncpy(s->group, specs[i], CMS_NAME_LEN));
    PetscCheck(s->group[0], model->comm, PETSC_ERR_USER_INPUT, "-fix: empty group name in entry %" PetscInt_FMT, i + 1);
    if (!colon || !colon[1]) {
      s->mask = (1 << CMS_MAX_COMP) - 1;
      continue;
    }
    for (const char *c = colon + 1; *c;) {
      PetscInt k, found = -1;
      for (k = CMS_MAX_COMP - 1; k >= 0; k--) {
        size_t l = strlen(comp_names[k]);
        if (!strncmp(c, comp_names[k], l)) {
          found = k;
          c += l;
          break;
        }
      }
      PetscCheck(found >= 0, model->comm, PETSC_ERR_USER_INPUT, "-fix %s:%s: unknown component \"%c\" (use x, y, z, rx, ry, rz)", s->group, colon + 1, *c);
      s->mask |= 1 << found;
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDofMapCheckGroups(CmsModel model)
{
  char list[1024] = "";

  PetscFunctionBeginUser;
  for (PetscInt g = 0; g < model->ngroups; g++) {
    PetscCall(PetscStrlcat(list, g ? ", " : "", sizeof(list)));
    PetscCall(PetscStrlcat(list, model->group_name[g], sizeof(list)));
  }
  for (PetscInt i = 0; i < model->nsupports + model->ninterfaces; i++) {
    const char *name = i < model->nsupports ? model->supports[i].group : model->interfaces[i - model->nsupports];
    PetscBool   found = PETSC_FALSE;
    for (PetscInt g = 0; g < model->ngroups && !found; g++) PetscCall(PetscStrcmp(name, model->group_name[g], &found));
    PetscCheck(found, model->comm, PETSC_ERR_USER_INPUT, "%s group \"%s\" is not a physical group of mesh %s (groups: %s)", i < model->nsupports ? "-fix" : "-interface", name, model->mesh_path, list[0] ? list : "none");
  }
  PetscFunctionReturn(0);
}

/* On the mesh rank: fixed-component masks and interface flags per node (old numbering). */
PetscErrorCode CmsDofMapNodeFlags(CmsModel model, const CmsMesh *mesh, PetscInt fixmask[], PetscBool iface[])
{
  PetscInt g;

  PetscFunctionBeginUser;
  for (PetscInt n = 0; n < mesh->nnodes; n++) {
    fixmask[n] = 0;
    iface[n]   = PETSC_FALSE;
  }
  for (PetscInt i = 0; i < model->nsupports; i++) {
    PetscCall(CmsMeshFindGroup(mesh, model->supports[i].group, &g));
    PetscCheck(mesh->groups[g].nnodes > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-fix group \"%s\" has no node on a solid element", model->supports[i].group);
    for (PetscInt k = 0; k < mesh->groups[g].nnodes; k++) fixmask[mesh->groups[g].nodes[k]] |= model->supports[i].mask & ((1 << model->ncomp) - 1);
  }
  for (PetscInt i = 0; i < model->ninterfaces; i++) {
    PetscInt nfixed = 0;

    PetscCall(CmsMeshFindGroup(mesh, model->interfaces[i], &g));
    PetscCheck(mesh->groups[g].nnodes > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-interface group \"%s\" has no node on a solid element", model->interfaces[i]);
    for (PetscInt k = 0; k < mesh->groups[g].nnodes; k++) {
      PetscInt n = mesh->groups[g].nodes[k];
      iface[n]   = PETSC_TRUE;
      if (fixmask[n]) nfixed++;
    }
    PetscCheck(!nfixed, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-interface group \"%s\" has %" PetscInt_FMT " nodes with DOFs fixed by -fix: a DOF cannot be both fixed and a boundary DOF", model->interfaces[i], nfixed);
  }
  PetscFunctionReturn(0);
}
