/* The distributed model: options, set-up on the mesh rank, distribution of nodes and elements. */
#include "flexcms.h"

PetscErrorCode CmsModelCreate(MPI_Comm comm, CmsModel *model)
{
  CmsModel m;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&m));
  m->comm  = comm;
  m->ncomp = 3;
  *model   = m;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelSetFromOptions(CmsModel model)
{
  char     *specs[256];
  PetscInt  n = 256;
  PetscBool set;

  PetscFunctionBeginUser;
  PetscOptionsBegin(model->comm, NULL, "flexcms model", NULL);
  PetscCall(PetscOptionsString("-mesh", "Gmsh MSH 4.1 mesh file (ASCII or binary)", NULL, model->mesh_path, model->mesh_path, sizeof(model->mesh_path), NULL));
  PetscCall(PetscOptionsStringArray("-fix", "Fixed supports: group[:components],... (components among x,y,z; default all)", NULL, specs, &n, &set));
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
  PetscOptionsEnd();
  PetscFunctionReturn(0);
}

/* Re-raise on every rank an error that happened on the mesh rank only. */
static PetscErrorCode RootStatus(MPI_Comm comm, PetscErrorCode ierr, const char what[])
{
  PetscErrorCode code = ierr;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Bcast(&code, 1, MPI_INT, 0, comm));
  PetscCheck(!code, comm, code, "%s failed (see the message above)", what);
  PetscFunctionReturn(0);
}

/* Packets sent to each rank, built on the mesh rank. */
typedef struct {
  PetscMPIInt *nint, *nreal;   /* per rank: node ints/reals */
  PetscMPIInt *eint, *ereal;   /* per rank: element ints/reals */
  PetscInt    *node_buf_i;     /* nodes in new order: id, interface, eq[ncomp] */
  PetscReal   *node_buf_r;     /* coords */
  PetscInt    *elem_buf_i;     /* per element: type, mat, id, nen, eq[ncomp*nen] */
  PetscReal   *elem_buf_r;     /* coords[3*nen] */
  PetscInt     globals[8];     /* nnodes, neq, nfixed, nboundary, nelems, ... */
  PetscInt    *node_count, *eq_count;
  PetscInt     type_count[CMS_ELEM_NTYPES];
} RootPackets;

static PetscErrorCode RootBuildPackets(CmsModel model, const CmsMesh *mesh, PetscMPIInt size, RootPackets *P, CmsTimer *timer)
{
  PetscMPIInt *epart, *npart;
  PetscInt    *fixmask, *newidx, *order, *node_eq, *mat_used, *count, *eoff;
  PetscBool   *iface;
  PetscInt     nn = mesh->nnodes, ne = mesh->nelems, nc = model->ncomp, neq = 0, nfixed = 0, nbound = 0;

  PetscFunctionBeginUser;
  /* materials used by elements */
  PetscCall(PetscCalloc1(model->nmat, &mat_used));
  for (PetscInt e = 0; e < ne; e++) mat_used[mesh->elem_group[e] >= 0 ? mesh->elem_group[e] : model->nmat - 1]++;
  PetscCall(CmsMaterialsCheckUsed(model, mat_used));
  PetscCall(PetscFree(mat_used));

  PetscCall(CmsStagePush(timer, CMS_STAGE_PARTITION));
  PetscCall(PetscMalloc2(ne, &epart, nn, &npart));
  PetscCall(CmsMeshPartition(mesh, size, epart, npart));
  /* new node numbering: by owning rank, file order inside a rank */
  PetscCall(PetscCalloc1(size + 1, &count));
  PetscCall(PetscMalloc3(nn, &newidx, nn, &order, (size_t)nn * nc, &node_eq));
  for (PetscInt n = 0; n < nn; n++) count[npart[n] + 1]++;
  for (PetscMPIInt r = 0; r < size; r++) count[r + 1] += count[r];
  PetscCall(PetscCalloc2(size, &P->node_count, size, &P->eq_count));
  for (PetscInt n = 0; n < nn; n++) {
    newidx[n]          = count[npart[n]]++;
    order[newidx[n]]   = n;
    P->node_count[npart[n]]++;
  }
  PetscCall(PetscFree(count));
  /* equations in the new node order: contiguous per rank */
  PetscCall(PetscMalloc2(nn, &fixmask, nn, &iface));
  PetscCall(CmsDofMapNodeFlags(model, mesh, fixmask, iface));
  for (PetscInt k = 0; k < nn; k++) {
    PetscInt n = order[k];
    for (PetscInt c = 0; c < nc; c++) {
      if (fixmask[n] & (1 << c)) {
        node_eq[n * nc + c] = -1;
        nfixed++;
      } else {
        node_eq[n * nc + c] = neq++;
        P->eq_count[npart[n]]++;
        if (iface[n]) nbound++;
      }
    }
  }
  PetscCheck(neq > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "every DOF of mesh %s is fixed", model->mesh_path);
  /* node packets */
  PetscCall(PetscCalloc4(size, &P->nint, size, &P->nreal, size, &P->eint, size, &P->ereal));
  PetscCall(PetscMalloc2((size_t)nn * (2 + nc), &P->node_buf_i, (size_t)nn * 3, &P->node_buf_r));
  for (PetscInt k = 0; k < nn; k++) {
    PetscInt n = order[k], *bi = &P->node_buf_i[(size_t)k * (2 + nc)];
    bi[0] = mesh->node_ids[n];
    bi[1] = iface[n];
    for (PetscInt c = 0; c < nc; c++) bi[2 + c] = node_eq[n * nc + c];
    for (PetscInt d = 0; d < 3; d++) P->node_buf_r[3 * k + d] = mesh->coords[3 * n + d];
    P->nint[npart[n]] += 2 + nc;
    P->nreal[npart[n]] += 3;
  }
  /* element packets, grouped by rank */
  PetscCall(PetscCalloc1(size + 1, &eoff));
  PetscCall(PetscArrayzero(P->type_count, CMS_ELEM_NTYPES));
  for (PetscInt e = 0; e < ne; e++) {
    PetscInt nen = mesh->elem_ptr[e + 1] - mesh->elem_ptr[e];
    P->eint[epart[e]] += 4 + nc * nen;
    P->ereal[epart[e]] += 3 * nen;
    P->type_count[mesh->elem_type[e]]++;
  }
  {
    PetscInt  *ioff, *roff, ni = 0, nr = 0;
    PetscCall(PetscMalloc2(size, &ioff, size, &roff));
    for (PetscMPIInt r = 0; r < size; r++) {
      ioff[r] = ni;
      roff[r] = nr;
      ni += P->eint[r];
      nr += P->ereal[r];
    }
    PetscCall(PetscMalloc2(ni, &P->elem_buf_i, nr, &P->elem_buf_r));
    for (PetscInt e = 0; e < ne; e++) {
      PetscInt        r = epart[e], nen = mesh->elem_ptr[e + 1] - mesh->elem_ptr[e];
      PetscInt       *bi = &P->elem_buf_i[ioff[r]];
      PetscReal      *br = &P->elem_buf_r[roff[r]];
      const PetscInt *en = &mesh->elem_nodes[mesh->elem_ptr[e]];

      bi[0] = mesh->elem_type[e];
      bi[1] = mesh->elem_group[e] >= 0 ? mesh->elem_group[e] : model->nmat - 1;
      bi[2] = mesh->elem_ids[e];
      bi[3] = nen;
      for (PetscInt a = 0; a < nen; a++) {
        for (PetscInt c = 0; c < nc; c++) bi[4 + a * nc + c] = node_eq[en[a] * nc + c];
        for (PetscInt d = 0; d < 3; d++) br[3 * a + d] = mesh->coords[3 * en[a] + d];
      }
      ioff[r] += 4 + nc * nen;
      roff[r] += 3 * nen;
    }
    PetscCall(PetscFree2(ioff, roff));
  }
  P->globals[0] = nn;
  P->globals[1] = neq;
  P->globals[2] = nfixed;
  P->globals[3] = nbound;
  P->globals[4] = ne;
  PetscCall(PetscFree(eoff));
  PetscCall(PetscFree2(fixmask, iface));
  PetscCall(PetscFree3(newidx, order, node_eq));
  PetscCall(PetscFree2(epart, npart));
  PetscCall(CmsStagePop(timer));
  PetscFunctionReturn(0);
}

static PetscErrorCode RootPacketsDestroy(RootPackets *P)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree4(P->nint, P->nreal, P->eint, P->ereal));
  PetscCall(PetscFree2(P->node_buf_i, P->node_buf_r));
  PetscCall(PetscFree2(P->elem_buf_i, P->elem_buf_r));
  PetscCall(PetscFree2(P->node_count, P->eq_count));
  PetscFunctionReturn(0);
}

static PetscErrorCode ScatterBuffer(MPI_Comm comm, const PetscMPIInt counts[], const void *sendbuf, MPI_Datatype type, size_t tsize, PetscMPIInt *nrecv, void **recvbuf)
{
  PetscMPIInt  rank, size, *displs = NULL;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Scatter(counts, 1, MPI_INT, nrecv, 1, MPI_INT, 0, comm));
  if (rank == 0) {
    PetscCall(PetscMalloc1(size, &displs));
    displs[0] = 0;
    for (PetscMPIInt r = 1; r < size; r++) displs[r] = displs[r - 1] + counts[r - 1];
  }
  PetscCall(PetscMalloc(PetscMax(*nrecv, 1) * tsize, recvbuf));
  PetscCallMPI(MPI_Scatterv(sendbuf, counts, displs, type, *recvbuf, *nrecv, type, 0, comm));
  PetscCall(PetscFree(displs));
  PetscFunctionReturn(0);
}

/* Group names and dimensions broadcast from the mesh rank. */
static PetscErrorCode BroadcastGroups(CmsModel model, const CmsMesh *mesh)
{
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(model->comm, &rank));
  if (rank == 0) model->ngroups = mesh->ngroups;
  PetscCallMPI(MPI_Bcast(&model->ngroups, 1, MPIU_INT, 0, model->comm));
  PetscCall(PetscMalloc2(model->ngroups, &model->group_name, model->ngroups, &model->group_dim));
  if (rank == 0)
    for (PetscInt g = 0; g < model->ngroups; g++) {
      PetscCall(PetscStrncpy(model->group_name[g], mesh->groups[g].name, CMS_NAME_LEN));
      model->group_dim[g] = mesh->groups[g].dim;
    }
  if (model->ngroups) {
    PetscCallMPI(MPI_Bcast(model->group_name, (PetscMPIInt)(model->ngroups * CMS_NAME_LEN), MPI_CHAR, 0, model->comm));
    PetscCallMPI(MPI_Bcast(model->group_dim, (PetscMPIInt)model->ngroups, MPIU_INT, 0, model->comm));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelSetUp(CmsModel model, CmsTimer *timer)
{
  PetscMPIInt    rank, size, n;
  CmsMesh        mesh;
  RootPackets    P;
  PetscErrorCode ierr = 0;
  PetscInt       nc   = model->ncomp;
  void          *buf_i, *buf_r;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(model->comm, &rank));
  PetscCallMPI(MPI_Comm_size(model->comm, &size));
  PetscCall(PetscMemzero(&mesh, sizeof(mesh)));
  PetscCall(PetscMemzero(&P, sizeof(P)));
  PetscCheck(model->mesh_path[0], model->comm, PETSC_ERR_USER_INPUT, "no mesh: give -mesh file.msh");

  PetscCall(CmsStagePush(timer, CMS_STAGE_READ));
  if (rank == 0) ierr = CmsMeshLoadGmsh(model->mesh_path, &mesh);
  PetscCall(RootStatus(model->comm, ierr, "reading the mesh"));
  PetscCall(CmsStagePop(timer));

  PetscCall(BroadcastGroups(model, &mesh));
  PetscCall(CmsDofMapCheckGroups(model));
  PetscCall(CmsMaterialsSetFromOptions(model));

  if (rank == 0) ierr = RootBuildPackets(model, &mesh, size, &P, timer);
  PetscCall(RootStatus(model->comm, ierr, "setting up the model"));
  if (rank == 0) PetscCall(CmsMeshDestroy(&mesh));

  PetscCall(CmsStagePush(timer, CMS_STAGE_PARTITION));
  PetscCallMPI(MPI_Bcast(P.globals, 8, MPIU_INT, 0, model->comm));
  PetscCallMPI(MPI_Bcast(P.type_count, CMS_ELEM_NTYPES, MPIU_INT, 0, model->comm));
  model->nnodes_global    = P.globals[0];
  model->neq_global       = P.globals[1];
  model->nfixed_global    = P.globals[2];
  model->nboundary_global = P.globals[3];
  model->nelems_global    = P.globals[4];
  PetscCall(PetscArraycpy(model->elem_type_count, P.type_count, CMS_ELEM_NTYPES));
  PetscCallMPI(MPI_Scatter(P.node_count, 1, MPIU_INT, &model->nnodes, 1, MPIU_INT, 0, model->comm));
  PetscCallMPI(MPI_Scatter(P.eq_count, 1, MPIU_INT, &model->neq, 1, MPIU_INT, 0, model->comm));
  PetscCallMPI(MPI_Exscan(&model->nnodes, &model->node_start, 1, MPIU_INT, MPI_SUM, model->comm));
  PetscCallMPI(MPI_Exscan(&model->neq, &model->eq_start, 1, MPIU_INT, MPI_SUM, model->comm));
  if (rank == 0) model->node_start = model->eq_start = 0;

  /* owned nodes */
  PetscCall(ScatterBuffer(model->comm, P.nint, P.node_buf_i, MPIU_INT, sizeof(PetscInt), &n, &buf_i));
  PetscCall(ScatterBuffer(model->comm, P.nreal, P.node_buf_r, MPIU_REAL, sizeof(PetscReal), &n, &buf_r));
  PetscCall(PetscMalloc4(model->nnodes, &model->node_ids, 3 * model->nnodes, &model->coords, nc * model->nnodes, &model->node_eq, PetscMax(model->neq, 1), &model->eq_boundary));
  {
    const PetscInt *bi = (const PetscInt *)buf_i;
    PetscInt        k  = 0;
    for (PetscInt a = 0; a < model->nnodes; a++) {
      model->node_ids[a] = bi[a * (2 + nc)];
      for (PetscInt c = 0; c < nc; c++) {
        PetscInt eq                  = bi[a * (2 + nc) + 2 + c];
        model->node_eq[a * nc + c] = eq;
        if (eq >= 0) {
          PetscCheck(eq == model->eq_start + k, PETSC_COMM_SELF, PETSC_ERR_PLIB, "equation numbering is not contiguous");
          model->eq_boundary[k++] = bi[a * (2 + nc) + 1] ? PETSC_TRUE : PETSC_FALSE;
        }
      }
    }
    PetscCall(PetscArraycpy(model->coords, (PetscReal *)buf_r, 3 * model->nnodes));
  }
  PetscCall(PetscFree(buf_i));
  PetscCall(PetscFree(buf_r));

  /* elements */
  PetscCall(ScatterBuffer(model->comm, P.eint, P.elem_buf_i, MPIU_INT, sizeof(PetscInt), &n, &buf_i));
  {
    const PetscInt *bi = (const PetscInt *)buf_i;
    PetscInt        ne = 0, nnod = 0;
    for (PetscInt k = 0; k < n; k += 4 + nc * bi[k + 3]) {
      ne++;
      nnod += bi[k + 3];
    }
    model->nelems = ne;
    PetscCall(PetscMalloc4(ne, &model->elem_type, ne, &model->elem_id, ne, &model->elem_mat, ne + 1, &model->elem_ptr));
    PetscCall(PetscMalloc1(nc * nnod, &model->elem_eq));
    model->elem_ptr[0] = 0;
    ne                 = 0;
    for (PetscInt k = 0; k < n; k += 4 + nc * bi[k + 3], ne++) {
      model->elem_type[ne]    = (CmsElemType)bi[k];
      model->elem_mat[ne]     = bi[k + 1];
      model->elem_id[ne]      = bi[k + 2];
      model->elem_ptr[ne + 1] = model->elem_ptr[ne] + bi[k + 3];
      PetscCall(PetscArraycpy(&model->elem_eq[nc * model->elem_ptr[ne]], &bi[k + 4], nc * bi[k + 3]));
    }
  }
  PetscCall(PetscFree(buf_i));
  PetscCall(ScatterBuffer(model->comm, P.ereal, P.elem_buf_r, MPIU_REAL, sizeof(PetscReal), &n, &buf_r));
  model->elem_coords = (PetscReal *)buf_r;
  if (rank == 0) PetscCall(RootPacketsDestroy(&P));
  PetscCall(CmsStagePop(timer));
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
  PetscCall(VecGetArray(*w, &a));
  for (PetscInt n = 0; n < model->nnodes; n++)
    for (PetscInt c = 0; c < model->ncomp; c++) {
      PetscInt eq = model->node_eq[n * model->ncomp + c];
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
  PetscCall(PetscFree(m->supports));
  PetscCall(PetscFree(m->interfaces));
  PetscCall(PetscFree2(m->mat, m->mat_name));
  PetscCall(PetscFree2(m->group_name, m->group_dim));
  PetscCall(PetscFree4(m->node_ids, m->coords, m->node_eq, m->eq_boundary));
  PetscCall(PetscFree4(m->elem_type, m->elem_id, m->elem_mat, m->elem_ptr));
  PetscCall(PetscFree(m->elem_eq));
  PetscCall(PetscFree(m->elem_coords));
  PetscCall(MatDestroy(&m->K));
  PetscCall(MatDestroy(&m->M));
  PetscCall(PetscFree(m));
  *model = NULL;
  PetscFunctionReturn(0);
}
