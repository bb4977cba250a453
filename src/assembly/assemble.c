/* Parallel assembly of the stiffness K and consistent mass M on the free DOFs, with exact
   preallocation from the element patterns (MATPREALLOCATOR). Elements touching RBE2 spiders
   are transformed first (K_e <- T^T K_e T), which eliminates the dependent nodes exactly. */
#include "flexcms.h"

static PetscLogEvent CMS_EVENT_ELEMENT = 0, CMS_EVENT_PATTERN = 0, CMS_EVENT_INSERT = 0;

#define CMS_GEN_MAX (CMS_ELEM_MAX_DOFS + 6 * CMS_ELEM_MAX_NODES)

static PetscErrorCode CreateOperator(CmsModel model, Mat P, const char name[], Mat *A)
{
  PetscFunctionBeginUser;
  PetscCall(MatCreate(model->comm, A));
  PetscCall(MatSetSizes(*A, model->neq, model->neq, model->neq_global, model->neq_global));
  PetscCall(MatSetType(*A, MATAIJ));
  PetscCall(MatPreallocatorPreallocate(P, PETSC_TRUE, *A));
  PetscCall(MatSetOption(*A, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(PetscObjectSetName((PetscObject)*A, name));
  PetscFunctionReturn(0);
}

/* Kernel matrices of element e (kernel DOF order); mass of the element. */
static PetscErrorCode ElementMatrices(CmsModel model, PetscInt e, PetscReal Ke[], PetscReal Me[], PetscReal *mass)
{
  const PetscReal *x  = &model->elem_coords[3 * model->elem_ptr[e]];
  PetscInt         nk = model->elem_kptr[e + 1] - model->elem_kptr[e];

  PetscFunctionBeginUser;
  switch (model->elem_type[e]) {
  case CMS_ELEM_BEAM2: {
    const CmsBeamGroup *b   = &model->beamgroups[model->elem_mat[e]];
    CmsBeamSection      sec = b->sec;
    PetscReal           len, ax[3] = {x[3] - x[0], x[4] - x[1], x[5] - x[2]}, cr;

    /* default orientation (symmetric sections only): global z, or y for a beam along z */
    cr = PetscSqrtReal(PetscSqr(ax[1] * sec.v[2] - ax[2] * sec.v[1]) + PetscSqr(ax[2] * sec.v[0] - ax[0] * sec.v[2]) + PetscSqr(ax[0] * sec.v[1] - ax[1] * sec.v[0]));
    if (!b->has_v && cr < 1e-8 * PetscSqrtReal(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2])) {
      sec.v[0] = 0;
      sec.v[1] = 1;
      sec.v[2] = 0;
    }
    PetscCall(CmsElemBeamMatrices(x, &model->mat[b->mat], &sec, Ke, Me, &len));
    *mass = model->mat[b->mat].rho * sec.A * len;
  } break;
  case CMS_ELEM_POINT: {
    const CmsPointMassGroup *p = &model->pmgroups[model->elem_mat[e]];
    PetscReal                M6[36];
    PetscCall(CmsElemPointMass(p->m, p->inertia, M6));
    for (PetscInt i = 0; i < nk; i++)
      for (PetscInt j = 0; j < nk; j++) {
        Ke[i * nk + j] = 0;
        Me[i * nk + j] = M6[i * 6 + j];
      }
    *mass = p->m;
  } break;
  default: {
    PetscReal vol;
    PetscCall(CmsElemSolidMatrices(model->elem_type[e], x, &model->mat[model->elem_mat[e]], Ke, Me, &vol));
    *mass = model->mat[model->elem_mat[e]].rho * vol;
  }
  }
  PetscFunctionReturn(0);
}

/* A' = T^T A T (nk x nk -> ng x ng), T row-major nk x ng. */
static void Congruence(PetscInt nk, PetscInt ng, const PetscReal T[], const PetscReal A[], PetscReal W[], PetscReal out[])
{
  for (PetscInt i = 0; i < nk; i++) /* W = A T */
    for (PetscInt j = 0; j < ng; j++) {
      PetscReal s = 0;
      for (PetscInt k = 0; k < nk; k++) s += A[i * nk + k] * T[k * ng + j];
      W[i * ng + j] = s;
    }
  for (PetscInt i = 0; i < ng; i++)
    for (PetscInt j = 0; j < ng; j++) {
      PetscReal s = 0;
      for (PetscInt k = 0; k < nk; k++) s += T[k * ng + i] * W[k * ng + j];
      out[i * ng + j] = s;
    }
}

PetscErrorCode CmsModelAssemble(CmsModel model, CmsTimer *timer)
{
  Mat            P;
  PetscReal     *Ke, *Me, *T, *W, *Kg, *Mg;
  PetscReal      mass = 0;
  PetscErrorCode fail = 0, fail_all;
  PetscInt       fail_elem = -1;

  PetscFunctionBeginUser;
  if (!CMS_EVENT_ELEMENT) {
    PetscCall(PetscLogEventRegister("CmsElemMatrices", MAT_CLASSID, &CMS_EVENT_ELEMENT));
    PetscCall(PetscLogEventRegister("CmsAsmPattern", MAT_CLASSID, &CMS_EVENT_PATTERN));
    PetscCall(PetscLogEventRegister("CmsAsmInsert", MAT_CLASSID, &CMS_EVENT_INSERT));
  }
  PetscCall(CmsStagePush(timer, CMS_STAGE_ASSEMBLE));
  PetscCall(MatDestroy(&model->K));
  PetscCall(MatDestroy(&model->M));
  PetscCall(PetscMalloc6(CMS_ELEM_MAX_DOFS * CMS_ELEM_MAX_DOFS, &Ke, CMS_ELEM_MAX_DOFS * CMS_ELEM_MAX_DOFS, &Me, CMS_ELEM_MAX_DOFS * CMS_GEN_MAX, &T, CMS_ELEM_MAX_DOFS * CMS_GEN_MAX, &W, CMS_GEN_MAX * CMS_GEN_MAX, &Kg, CMS_GEN_MAX * CMS_GEN_MAX, &Mg));
  /* exact nonzero pattern: insert every element's assembled DOF pattern once */
  PetscCall(PetscLogEventBegin(CMS_EVENT_PATTERN, 0, 0, 0, 0));
  PetscCall(MatCreate(model->comm, &P));
  PetscCall(MatSetSizes(P, model->neq, model->neq, model->neq_global, model->neq_global));
  PetscCall(MatSetType(P, MATPREALLOCATOR));
  PetscCall(MatSetUp(P));
  PetscCall(PetscArrayzero(Kg, CMS_GEN_MAX * CMS_GEN_MAX));
  for (PetscInt e = 0; e < model->nelems; e++) {
    PetscInt        ng  = model->elem_gptr[e + 1] - model->elem_gptr[e];
    const PetscInt *eqs = &model->elem_geq[model->elem_gptr[e]];
    PetscCall(MatSetValues(P, ng, eqs, ng, eqs, Kg, INSERT_VALUES));
  }
  PetscCall(MatAssemblyBegin(P, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(P, MAT_FINAL_ASSEMBLY));
  PetscCall(CreateOperator(model, P, "K", &model->K));
  PetscCall(MatDuplicate(model->K, MAT_DO_NOT_COPY_VALUES, &model->M));
  PetscCall(MatSetOption(model->M, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(PetscObjectSetName((PetscObject)model->M, "M"));
  PetscCall(MatDestroy(&P));
  PetscCall(PetscLogEventEnd(CMS_EVENT_PATTERN, 0, 0, 0, 0));

  /* An element failure (inverted element, bad section) is recorded and made collective before
     the assembly so that no rank waits forever in MatAssemblyBegin. */
  for (PetscInt e = 0; e < model->nelems && !fail; e++) {
    PetscInt        nk = model->elem_kptr[e + 1] - model->elem_kptr[e], ng = model->elem_gptr[e + 1] - model->elem_gptr[e];
    const PetscInt *eqs = &model->elem_geq[model->elem_gptr[e]];
    PetscBool       has_dep = PETSC_FALSE;
    PetscReal       me = 0;

    PetscCall(PetscLogEventBegin(CMS_EVENT_ELEMENT, 0, 0, 0, 0));
    fail = ElementMatrices(model, e, Ke, Me, &me);
    PetscCall(PetscLogEventEnd(CMS_EVENT_ELEMENT, 0, 0, 0, 0));
    if (fail) {
      fail_elem = e;
      break;
    }
    mass += me;
    for (PetscInt a = model->elem_ptr[e]; a < model->elem_ptr[e + 1]; a++) has_dep = (PetscBool)(has_dep || model->elem_dep[a] >= 0);
    PetscCall(PetscLogEventBegin(CMS_EVENT_INSERT, 0, 0, 0, 0));
    if (has_dep) {
      PetscCall(CmsModelElementTransform(model, e, nk, ng, T));
      Congruence(nk, ng, T, Ke, W, Kg);
      Congruence(nk, ng, T, Me, W, Mg);
      PetscCall(MatSetValues(model->K, ng, eqs, ng, eqs, Kg, ADD_VALUES));
      PetscCall(MatSetValues(model->M, ng, eqs, ng, eqs, Mg, ADD_VALUES));
    } else {
      PetscCall(MatSetValues(model->K, nk, eqs, nk, eqs, Ke, ADD_VALUES));
      PetscCall(MatSetValues(model->M, nk, eqs, nk, eqs, Me, ADD_VALUES));
    }
    PetscCall(PetscLogEventEnd(CMS_EVENT_INSERT, 0, 0, 0, 0));
  }
  PetscCallMPI(MPI_Allreduce(&fail, &fail_all, 1, MPI_INT, MPI_MAX, model->comm));
  if (fail_all) {
    if (fail_elem >= 0) PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "flexcms: element %" PetscInt_FMT " (%s) of mesh %s is invalid (see above)\n", model->elem_id[fail_elem], CmsElemTypeNames[model->elem_type[fail_elem]], model->mesh_path));
    SETERRQ(model->comm, fail_all, "assembly failed: bad element in mesh %s (see above)", model->mesh_path);
  }
  PetscCall(MatAssemblyBegin(model->K, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyBegin(model->M, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(model->K, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(model->M, MAT_FINAL_ASSEMBLY));
  PetscCall(MatSetOption(model->K, MAT_SYMMETRIC, PETSC_TRUE));
  PetscCall(MatSetOption(model->M, MAT_SYMMETRIC, PETSC_TRUE));
  PetscCall(MatSetOption(model->K, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
  PetscCall(MatSetOption(model->M, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
  PetscCallMPI(MPI_Allreduce(&mass, &model->mass_total, 1, MPIU_REAL, MPIU_SUM, model->comm));
  PetscCall(PetscFree6(Ke, Me, T, W, Kg, Mg));
  PetscCall(CmsStagePop(timer));
  PetscFunctionReturn(0);
}
