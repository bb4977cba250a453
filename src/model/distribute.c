/* CmsModelSetUp: the mesh read and the packets built on rank 0 (setup.c), then scattered, and
   every rank's nodes, equations and elements unpacked. */
#include "setupimpl.h"

/* Re-raise on every rank an error that happened on the mesh rank only. */
static PetscErrorCode RootStatus(MPI_Comm comm, PetscErrorCode ierr, const char what[])
{
  PetscErrorCode code = ierr;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Bcast(&code, 1, MPI_INT, 0, comm));
  PetscCheck(!code, comm, code, "%s failed (see the message above)", what);
  PetscFunctionReturn(0);
}

static PetscErrorCode ScatterBuffer(MPI_Comm comm, const PetscMPIInt counts[], const void *sendbuf, MPI_Datatype type, size_t tsize, PetscMPIInt *nrecv, void **recvbuf)
{
  PetscMPIInt rank, size, *displs = NULL;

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

#define PACKET_LEN(bi, k) (CMS_ELEM_HEAD + (bi)[(k) + 4] * (2 + (bi)[(k) + 5]))

/* The spiders an element's nodes depend on, in the order of first appearance. */
static PetscInt ElementSpiders(PetscInt nen, const PetscInt dep[], PetscInt sp[])
{
  PetscInt nsp = 0;

  for (PetscInt a = 0; a < nen; a++) {
    PetscInt j;
    if (dep[a] < 0) continue;
    for (j = 0; j < nsp; j++)
      if (sp[j] == dep[a]) break;
    if (j == nsp) sp[nsp++] = dep[a];
  }
  return nsp;
}

/* Unpack this rank's elements; build the assembled ("generalized") equation lists: kernel DOFs
   of independent nodes, then 6 per spider touched. */
static PetscErrorCode UnpackElements(CmsModel model, const PetscInt *bi, PetscMPIInt n)
{
  PetscInt ne = 0, nnod = 0, nk = 0, ng = 0;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < n; k += PACKET_LEN(bi, k)) {
    PetscInt nen = bi[k + 4], kc = bi[k + 5], sp[CMS_ELEM_MAX_NODES];
    ne++;
    nnod += nen;
    nk += kc * nen;
    for (PetscInt a = 0; a < nen; a++) ng += bi[k + CMS_ELEM_HEAD + a] < 0 ? kc : 0;
    ng += 6 * ElementSpiders(nen, &bi[k + CMS_ELEM_HEAD], sp);
  }
  model->nelems = ne;
  PetscCall(PetscMalloc5(ne, &model->elem_type, ne, &model->elem_id, ne, &model->elem_ord, ne, &model->elem_mat, ne + 1, &model->elem_ptr));
  PetscCall(PetscMalloc4(ne + 1, &model->elem_kptr, ne + 1, &model->elem_gptr, PetscMax(nnod, 1), &model->elem_dep, PetscMax(nnod, 1), &model->elem_node));
  PetscCall(PetscMalloc2(PetscMax(nk, 1), &model->elem_keq, PetscMax(ng, 1), &model->elem_geq));
  model->elem_ptr[0] = model->elem_kptr[0] = model->elem_gptr[0] = 0;
  ne                                                              = 0;
  for (PetscInt k = 0; k < n; k += PACKET_LEN(bi, k), ne++) {
    PetscInt        nen = bi[k + 4], kc = bi[k + 5], nsp, sp[CMS_ELEM_MAX_NODES];
    const PetscInt *dep = &bi[k + CMS_ELEM_HEAD], *node = dep + nen, *eq = node + nen;
    PetscInt       *g   = &model->elem_geq[model->elem_gptr[ne]];

    model->elem_type[ne]     = (CmsElemType)bi[k];
    model->elem_mat[ne]      = bi[k + 1];
    model->elem_id[ne]       = bi[k + 2];
    model->elem_ord[ne]      = bi[k + 3];
    model->elem_ptr[ne + 1]  = model->elem_ptr[ne] + nen;
    model->elem_kptr[ne + 1] = model->elem_kptr[ne] + kc * nen;
    PetscCall(PetscArraycpy(&model->elem_dep[model->elem_ptr[ne]], dep, nen));
    PetscCall(PetscArraycpy(&model->elem_node[model->elem_ptr[ne]], node, nen));
    PetscCall(PetscArraycpy(&model->elem_keq[model->elem_kptr[ne]], eq, kc * nen));
    for (PetscInt a = 0; a < nen; a++)
      if (dep[a] < 0)
        for (PetscInt c = 0; c < kc; c++) *g++ = eq[a * kc + c];
    nsp = ElementSpiders(nen, dep, sp);
    for (PetscInt j = 0; j < nsp; j++)
      for (PetscInt c = 0; c < 6; c++) *g++ = model->spiders[sp[j]].eq[c];
    model->elem_gptr[ne + 1] = (PetscInt)(g - model->elem_geq);
  }
  PetscFunctionReturn(0);
}

/* This rank's nodes: ids, components, equations (contiguous), boundary flags, coordinates. */
static PetscErrorCode UnpackNodes(CmsModel model, const PetscInt *bi, const PetscReal *br)
{
  PetscInt k = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc4(model->nnodes, &model->node_ids, 3 * model->nnodes, &model->coords, CMS_MAX_COMP * model->nnodes, &model->node_eq, PetscMax(model->neq, 1), &model->eq_boundary));
  PetscCall(PetscMalloc4(model->nnodes, &model->node_ncomp, model->nnodes, &model->node_spider, model->nnodes, &model->node_attach, model->nnodes, &model->node_keep));
  model->ndof = 0;
  for (PetscInt a = 0; a < model->nnodes; a++) {
    const PetscInt *ni = &bi[a * CMS_NODE_INTS];
    model->node_ids[a]    = ni[0];
    model->node_ncomp[a]  = ni[1];
    model->node_spider[a] = ni[3];
    model->node_attach[a] = ni[4];
    model->node_keep[a]   = ni[5];
    model->ndof += ni[1];
    for (PetscInt c = 0; c < CMS_MAX_COMP; c++) {
      PetscInt eq                          = ni[6 + c];
      model->node_eq[a * CMS_MAX_COMP + c] = eq;
      if (eq >= 0) {
        PetscCheck(eq == model->eq_start + k, PETSC_COMM_SELF, PETSC_ERR_PLIB, "equation numbering is not contiguous");
        model->eq_boundary[k++] = ni[2] ? PETSC_TRUE : PETSC_FALSE;
      }
    }
  }
  for (; k < model->neq; k++) model->eq_boundary[k] = PETSC_FALSE; /* RBE3 multipliers */
  PetscCall(PetscArraycpy(model->coords, br, 3 * model->nnodes));
  PetscFunctionReturn(0);
}

/* The global counts and the ranks' blocks, from rank 0's packets. */
static PetscErrorCode Globals(CmsModel model, RootPackets *P)
{
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(model->comm, &rank));
  PetscCallMPI(MPI_Bcast(P->globals, 9, MPIU_INT, 0, model->comm));
  PetscCallMPI(MPI_Bcast(P->type_count, CMS_ELEM_NTYPES, MPIU_INT, 0, model->comm));
  PetscCallMPI(MPI_Bcast(&P->point_mass, 1, MPIU_REAL, 0, model->comm));
  if (model->nspiders) PetscCallMPI(MPI_Bcast(model->spiders, (PetscMPIInt)(model->nspiders * sizeof(CmsSpider)), MPI_BYTE, 0, model->comm));
  model->nnodes_global    = P->globals[0];
  model->neq_global       = P->globals[1];
  model->nfixed_global    = P->globals[2];
  model->nboundary_global = P->globals[3];
  model->nelems_global    = P->globals[4];
  model->nbeams_global    = P->globals[5];
  model->npoints_global   = P->globals[6];
  model->nlag_global      = P->globals[7];
  model->nparts_global    = P->globals[8];
  model->mass_points      = P->point_mass;
  model->nshells_global   = P->type_count[CMS_ELEM_TRI3] + P->type_count[CMS_ELEM_QUAD4];
  PetscCall(PetscArraycpy(model->elem_type_count, P->type_count, CMS_ELEM_NTYPES));
  PetscCallMPI(MPI_Scatter(P->node_count, 1, MPIU_INT, &model->nnodes, 1, MPIU_INT, 0, model->comm));
  PetscCallMPI(MPI_Scatter(P->eq_count, 1, MPIU_INT, &model->neq, 1, MPIU_INT, 0, model->comm));
  PetscCall(CmsExclusiveScan(model->comm, model->nnodes, &model->node_start));
  PetscCall(CmsExclusiveScan(model->comm, model->neq, &model->eq_start));
  PetscFunctionReturn(0);
}

/* Rank 0: read the mesh in its format, keeping the line elements of the beam groups and the
   surface elements of the shell groups. */
static PetscErrorCode RootRead(CmsModel model, CmsMesh *mesh)
{
  const char       **bn;
  CmsMeshReadOptions ro;
  PetscErrorCode     ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(model->nbeamgroups + model->nshellgroups, 1), &bn));
  for (PetscInt b = 0; b < model->nbeamgroups; b++) bn[b] = model->beamgroups[b].group;
  for (PetscInt b = 0; b < model->nshellgroups; b++) bn[model->nbeamgroups + b] = model->shellgroups[b].group;
  ro.nbeam        = model->nbeamgroups;
  ro.beam_groups  = bn;
  ro.nshell       = model->nshellgroups;
  ro.shell_groups = bn + model->nbeamgroups;
  ierr           = CmsMeshLoad(model->mesh_path, model->mesh_format, &ro, mesh);
  PetscCall(PetscFree(bn));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelSetUp(CmsModel model)
{
  PetscMPIInt    rank, size, n;
  CmsMesh        mesh;
  RootPackets    P;
  PetscErrorCode ierr = 0;
  void          *buf_i, *buf_r;

  PetscFunctionBeginUser;
  if (model->raw) { /* -matrices: nodes from the DOF map, operators from the files */
    PetscCall(CmsModelSetUpRaw(model));
    PetscFunctionReturn(0);
  }
  PetscCallMPI(MPI_Comm_rank(model->comm, &rank));
  PetscCallMPI(MPI_Comm_size(model->comm, &size));
  PetscCall(PetscMemzero(&mesh, sizeof(mesh)));
  PetscCall(PetscMemzero(&P, sizeof(P)));
  PetscCheck(model->mesh_path[0], model->comm, PETSC_ERR_USER_INPUT, "no mesh: give -mesh file.msh");

  PetscCall(CmsLogStagePush(CMS_STAGE_READ));
  if (rank == 0) ierr = RootRead(model, &mesh);
  PetscCall(RootStatus(model->comm, ierr, "reading the mesh"));
  PetscCall(CmsLogStagePop());

  PetscCall(BroadcastGroups(model, &mesh));
  ierr = CmsDofMapCheckGroups(model);
  if (!ierr) ierr = CmsMaterialsSetFromOptions(model);
  if (!ierr) ierr = CmsModelShellMassesFromOptions(model);
  if (ierr && rank == 0) PetscCall(CmsMeshDestroy(&mesh));
  PetscCall(ierr);
  for (PetscInt b = 0; b < model->nbeamgroups; b++) {
    model->beamgroups[b].mat = model->nmat - 1;
    for (PetscInt g = 0; g < model->ngroups; g++) {
      PetscBool same;
      PetscCall(PetscStrcmp(model->group_name[g], model->beamgroups[b].group, &same));
      if (same) model->beamgroups[b].mat = g;
    }
  }
  for (PetscInt b = 0; b < model->nshellgroups; b++) {
    model->shellgroups[b].mat = model->nmat - 1;
    for (PetscInt g = 0; g < model->ngroups; g++) {
      PetscBool same;
      PetscCall(PetscStrcmp(model->group_name[g], model->shellgroups[b].group, &same));
      if (same) model->shellgroups[b].mat = g;
    }
  }

  if (rank == 0) {
    ierr = RootBuildPackets(model, &mesh, size, &P);
    PetscCall(CmsMeshDestroy(&mesh));
    if (ierr) PetscCall(RootPacketsDestroy(&P));
  }
  PetscCall(RootStatus(model->comm, ierr, "setting up the model"));

  PetscCall(CmsLogStagePush(CMS_STAGE_PARTITION));
  PetscCall(Globals(model, &P));
  PetscCall(ScatterBuffer(model->comm, P.nint, P.node_buf_i, MPIU_INT, sizeof(PetscInt), &n, &buf_i));
  PetscCall(ScatterBuffer(model->comm, P.nreal, P.node_buf_r, MPIU_REAL, sizeof(PetscReal), &n, &buf_r));
  PetscCall(UnpackNodes(model, (const PetscInt *)buf_i, (const PetscReal *)buf_r));
  PetscCall(PetscFree(buf_i));
  PetscCall(PetscFree(buf_r));
  PetscCall(CmsExclusiveScan(model->comm, model->ndof, &model->dof_start));
  PetscCallMPI(MPI_Allreduce(&model->ndof, &model->ndof_global, 1, MPIU_INT, MPI_SUM, model->comm));
  PetscCall(ScatterBuffer(model->comm, P.eint, P.elem_buf_i, MPIU_INT, sizeof(PetscInt), &n, &buf_i));
  PetscCall(UnpackElements(model, (const PetscInt *)buf_i, n));
  PetscCall(PetscFree(buf_i));
  PetscCall(ScatterBuffer(model->comm, P.ereal, P.elem_buf_r, MPIU_REAL, sizeof(PetscReal), &n, &buf_r));
  model->elem_coords = (PetscReal *)buf_r;
  if (rank == 0) PetscCall(RootPacketsDestroy(&P));
  PetscCall(CmsLogStagePop());
  PetscFunctionReturn(0);
}
