/* The model object: create, options, views for the layers above, operators, destroy. */
#include "rawmodel.h"

const char *const CmsAssemblyTypes[] = {"csr", "petsc"};

PetscErrorCode CmsModelCreate(MPI_Comm comm, CmsModel *model)
{
  CmsModel m;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&m));
  m->comm           = comm;
  m->node_order_bfs = PETSC_TRUE;
  *model            = m;
  PetscFunctionReturn(0);
}

/* -fix group[:components],... and -interface group,... */
static PetscErrorCode SupportsAndInterfacesFromOptions(CmsModel model, PetscOptionItems *PetscOptionsObject)
{
  char     *specs[256];
  PetscInt  n = 256;
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsStringArray("-fix", "Fixed supports: group[:components],... (components among x,y,z,rx,ry,rz; default all)", NULL, specs, &n, &set));
  if (set) {
    PetscCall(CmsModelParseSupports(model, n, specs));
    for (PetscInt i = 0; i < n; i++) PetscCall(PetscFree(specs[i]));
  }
  n = 256;
  PetscCall(PetscOptionsStringArray("-interface", "Interface groups: every DOF of their nodes is a boundary DOF", NULL, specs, &n, &set));
  if (set) {
    PetscCall(PetscFree(model->interfaces));
    PetscCall(PetscCalloc1(n, &model->interfaces));
    model->ninterfaces = n;
    for (PetscInt i = 0; i < n; i++) {
      PetscCall(PetscStrncpy(model->interfaces[i], specs[i], CMS_NAME_LEN));
      PetscCall(PetscFree(specs[i]));
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelSetFromOptions(CmsModel model)
{
  char      type[32], formats[256];
  PetscBool found = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(CmsMeshFormatRegisterAll());
  PetscCall(CmsMeshFormatList(formats, sizeof(formats)));
  { /* an input deck's model options go below the user's before any is read */
    const CmsMeshFormat *fmt = NULL;
    PetscCall(PetscOptionsGetString(NULL, NULL, "-mesh", model->mesh_path, sizeof(model->mesh_path), NULL));
    PetscCall(PetscOptionsGetString(NULL, NULL, "-mesh_format", model->mesh_format, sizeof(model->mesh_format), NULL));
    if (model->mesh_path[0]) PetscCall(CmsMeshFormatFind(model->mesh_path, model->mesh_format, &fmt));
    PetscCall(CmsModelDeckSetFromOptions(model, fmt));
  }
  PetscOptionsBegin(model->comm, NULL, "flexcms model", NULL);
  PetscCall(PetscOptionsString("-mesh", "Mesh file; its format from the extension or -mesh_format", NULL, model->mesh_path, model->mesh_path, sizeof(model->mesh_path), NULL));
  PetscCall(PetscOptionsString("-mesh_format", formats, NULL, model->mesh_format, model->mesh_format, sizeof(model->mesh_format), NULL));
  PetscCall(SupportsAndInterfacesFromOptions(model, PetscOptionsObject));
  PetscCall(CmsModelRawSetFromOptions(model, PetscOptionsObject));
  {
    const char *orders[] = {"input", "bfs"};
    PetscInt    o        = model->node_order_bfs ? 1 : 0;
    PetscCall(PetscOptionsEList("-cms_node_order", "Node numbering inside a rank: bfs (breadth-first, locality of the sparse products) or input (the mesh file's order)", NULL, orders, 2, orders[o], &o, NULL));
    model->node_order_bfs = (PetscBool)(o == 1);
  }
  PetscCall(PetscStrncpy(type, CmsAssemblyTypes[model->assembly], sizeof(type)));
  PetscCall(PetscOptionsBool("-cms_allow_free_components", "A part of the model not connected to the rest and without support or interface is a warning instead of an error", NULL, model->allow_free_parts, &model->allow_free_parts, NULL));
  PetscCall(PetscOptionsString("-cms_assembly", "Assembly of K and M: csr (own CSR pattern and values, fast) or petsc (MATPREALLOCATOR and MatSetValues, a cross-check)", NULL, type, type, sizeof(type), NULL));
  { /* read where the products are made (CmsMatMatMult); here for -help and an early check of the value */
    PetscBool blocks = PETSC_TRUE;
    PetscCall(PetscOptionsBool("-cms_spmm_node_blocks", "Sparse x dense products multiply alpha I_3 node blocks (the mass of solid elements) with one scalar per 3 x 3 block", NULL, blocks, &blocks, NULL));
  }
  PetscOptionsEnd();
  for (PetscInt i = 0; i < 2 && !found; i++) {
    PetscCall(PetscStrcmp(type, CmsAssemblyTypes[i], &found));
    if (found) model->assembly = (CmsAssemblyType)i;
  }
  PetscCheck(found, model->comm, PETSC_ERR_USER_INPUT, "-cms_assembly %s: use csr or petsc", type);
  if (model->mesh_path[0]) {
    const CmsMeshFormat *fmt;
    PetscCall(CmsMeshFormatFind(model->mesh_path, model->mesh_format, &fmt)); /* an unknown format now, not after the set-up */
  }
  PetscCall(CmsModelAttachmentsSetFromOptions(model));
  PetscCall(CmsModelShellsSetFromOptions(model));
  PetscCall(CmsModelRawLoadMap(model));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelSetKeepGroups(CmsModel model, const char opt[], const char groups[])
{
  PetscFunctionBeginUser;
  PetscCall(PetscStrncpy(model->keep_groups, groups ? groups : "", sizeof(model->keep_groups)));
  PetscCall(PetscStrncpy(model->keep_opt, opt ? opt : "", sizeof(model->keep_opt)));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelGetKeepFlags(CmsModel model, const PetscInt **flag)
{
  PetscFunctionBeginUser;
  *flag = model->keep_groups[0] ? model->node_keep : NULL;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelGetComm(CmsModel model, MPI_Comm *comm)
{
  PetscFunctionBeginUser;
  *comm = model->comm;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelGetNodes(CmsModel model, CmsModelNodes *v)
{
  PetscFunctionBeginUser;
  v->nglobal     = model->nnodes_global;
  v->start       = model->node_start;
  v->n           = model->nnodes;
  v->id          = model->node_ids;
  v->x           = model->coords;
  v->ncomp       = model->node_ncomp;
  v->eq          = model->node_eq;
  v->spider      = model->node_spider;
  v->attach      = model->node_attach;
  v->ndof_global = model->ndof_global;
  v->dof_start   = model->dof_start;
  v->ndof        = model->ndof;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelGetEquations(CmsModel model, CmsModelEquations *v)
{
  PetscFunctionBeginUser;
  v->nglobal          = model->neq_global;
  v->start            = model->eq_start;
  v->n                = model->neq;
  v->boundary         = model->eq_boundary;
  v->nboundary_global = model->nboundary_global;
  v->nfixed_global    = model->nfixed_global;
  v->nlag_global      = model->nlag_global;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelGetElements(CmsModel model, CmsModelElements *v)
{
  PetscFunctionBeginUser;
  v->n    = model->nelems;
  v->type = model->elem_type;
  v->id   = model->elem_id;
  v->ord  = model->elem_ord;
  v->prop = model->elem_mat;
  v->ptr  = model->elem_ptr;
  v->x    = model->elem_coords;
  v->node = model->elem_node;
  v->dep  = model->elem_dep;
  v->kptr = model->elem_kptr;
  v->keq  = model->elem_keq;
  v->gptr = model->elem_gptr;
  v->geq  = model->elem_geq;
  v->nglobal = model->nelems_global;
  PetscCall(PetscArraycpy(v->type_count, model->elem_type_count, CMS_ELEM_NTYPES));
  v->nbeams_global  = model->nbeams_global;
  v->npoints_global = model->npoints_global;
  v->nshells_global = model->nshells_global;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelGetParts(CmsModel model, CmsModelParts *v)
{
  PetscFunctionBeginUser;
  v->nmat     = model->nmat;
  v->mat      = model->mat;
  v->mat_name = (const char(*)[CMS_NAME_LEN])model->mat_name;
  v->nbeam    = model->nbeamgroups;
  v->beam     = model->beamgroups;
  v->nshell   = model->nshellgroups;
  v->shell    = model->shellgroups;
  v->npm      = model->npmgroups;
  v->pm       = model->pmgroups;
  v->nspider  = model->nspiders;
  v->spider   = model->spiders;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelGetInfo(CmsModel model, CmsModelInfo *v)
{
  PetscFunctionBeginUser;
  v->mesh_path   = model->mesh_path;
  v->ngroups     = model->ngroups;
  v->group_name  = (const char(*)[CMS_NAME_LEN])model->group_name;
  v->group_dim   = model->group_dim;
  v->mass_total  = model->mass_total;
  v->mass_points = model->mass_points;
  v->nparts      = model->nparts_global;
  v->matrices    = (PetscBool)(model->raw != NULL);
  v->components  = (PetscBool)(!model->raw || model->raw->has_map);
  v->coordinates = (PetscBool)(!model->raw || (model->raw->has_map && model->raw->map.has_coords));
  v->deck_report = model->deck_report;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelGetAssemblyType(CmsModel model, CmsAssemblyType *type)
{
  PetscFunctionBeginUser;
  *type = model->assembly;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelFindGroup(CmsModel model, const char name[], PetscInt *g)
{
  PetscFunctionBeginUser;
  *g = -1;
  for (PetscInt k = 0; k < model->ngroups && *g < 0; k++) {
    PetscBool same;
    PetscCall(PetscStrcmp(model->group_name[k], name, &same));
    if (same) *g = k;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelGetOperators(CmsModel model, Mat *K, Mat *M)
{
  PetscFunctionBeginUser;
  if (K) *K = model->K;
  if (M) *M = model->M;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelSetOperators(CmsModel model, Mat K, Mat M, PetscReal mass)
{
  PetscFunctionBeginUser;
  PetscCall(PetscObjectReference((PetscObject)K));
  PetscCall(PetscObjectReference((PetscObject)M));
  PetscCall(MatDestroy(&model->K));
  PetscCall(MatDestroy(&model->M));
  model->K          = K;
  model->M          = M;
  model->mass_total = mass;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelGetBoundaryIS(CmsModel model, IS *is_b)
{
  PetscInt *idx, nb = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(model->neq, &idx));
  for (PetscInt k = 0; k < model->neq; k++)
    if (model->eq_boundary[k]) idx[nb++] = model->eq_start + k;
  PetscCall(ISCreateGeneral(model->comm, nb, idx, PETSC_OWN_POINTER, is_b));
  PetscFunctionReturn(0);
}

/* A fixed pseudo-random weight in [-1, 1) for (node id, component): splitmix64. */
static PetscReal HashWeight(PetscInt id, PetscInt c)
{
  uint64_t z = (uint64_t)id * 6364136223846793005ULL + (uint64_t)c * 1442695040888963407ULL + 0x9E3779B97F4A7C15ULL;
  z          = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z          = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z          = z ^ (z >> 31);
  return (PetscReal)(z >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

PetscErrorCode CmsModelGetSignWeights(CmsModel model, Vec *w)
{
  PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCall(VecCreateMPI(model->comm, model->neq, model->neq_global, w));
  PetscCall(VecZeroEntries(*w));
  PetscCall(VecGetArray(*w, &a));
  for (PetscInt n = 0; n < model->nnodes; n++)
    for (PetscInt c = 0; c < model->node_ncomp[n]; c++) {
      PetscInt eq = model->node_eq[n * CMS_MAX_COMP + c];
      if (eq >= 0) a[eq - model->eq_start] = HashWeight(model->node_ids[n], c);
    }
  PetscCall(VecRestoreArray(*w, &a));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelDestroy(CmsModel *model)
{
  CmsModel m = *model;

  PetscFunctionBeginUser;
  if (!m) PetscFunctionReturn(0);
  PetscCall(PetscFree(m->deck_report));
  PetscCall(PetscFree(m->supports));
  PetscCall(PetscFree(m->interfaces));
  PetscCall(PetscFree2(m->mat, m->mat_name));
  PetscCall(PetscFree2(m->group_name, m->group_dim));
  PetscCall(PetscFree(m->spiders));
  PetscCall(PetscFree(m->rbe3w));
  PetscCall(PetscFree(m->beamgroups));
  PetscCall(PetscFree(m->shellgroups));
  PetscCall(PetscFree(m->pmgroups));
  PetscCall(PetscFree4(m->node_ids, m->coords, m->node_eq, m->eq_boundary));
  PetscCall(PetscFree4(m->node_ncomp, m->node_spider, m->node_attach, m->node_keep));
  PetscCall(PetscFree5(m->elem_type, m->elem_id, m->elem_ord, m->elem_mat, m->elem_ptr));
  PetscCall(PetscFree4(m->elem_kptr, m->elem_gptr, m->elem_dep, m->elem_node));
  PetscCall(PetscFree2(m->elem_keq, m->elem_geq));
  PetscCall(PetscFree(m->elem_coords));
  PetscCall(MatDestroy(&m->K));
  PetscCall(MatDestroy(&m->M));
  PetscCall(CmsModelRawDestroy(m));
  PetscCall(PetscFree(m));
  *model = NULL;
  PetscFunctionReturn(0);
}
