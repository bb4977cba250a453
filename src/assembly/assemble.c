/* Parallel assembly of the stiffness K and consistent mass M on the free DOFs. Elements touching
   RBE2 spiders are transformed first (K_e <- T^T K_e T), which eliminates the dependent nodes
   exactly. Two independent assemblies (-cms_assembly): csr (default, csr.c) builds the exact
   CSR pattern and values itself and creates the matrices in one step; petsc preallocates
   exactly from the element patterns (MATPREALLOCATOR) and adds with MatSetValues. */
#include "assembly.h"

static PetscLogEvent CMS_EVENT_ELEMENT = 0, CMS_EVENT_PATTERN = 0, CMS_EVENT_INSERT = 0;

const char *const CmsAssemblyTypes[] = {"csr", "petsc"};

typedef PetscErrorCode (*AddElementFn)(void *, PetscInt, const PetscInt[], const PetscReal[], const PetscReal[]);

/* -cms_assembly petsc: the pattern through MATPREALLOCATOR, K and M preallocated exactly. */
static PetscErrorCode PetscPattern(CmsModel model, PetscReal Kg[])
{
  Mat P;

  PetscFunctionBeginUser;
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
  PetscCall(MatCreate(model->comm, &model->K));
  PetscCall(MatSetSizes(model->K, model->neq, model->neq, model->neq_global, model->neq_global));
  PetscCall(MatSetType(model->K, MATAIJ));
  PetscCall(MatPreallocatorPreallocate(P, PETSC_TRUE, model->K));
  PetscCall(MatSetOption(model->K, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(MatDuplicate(model->K, MAT_DO_NOT_COPY_VALUES, &model->M));
  PetscCall(MatDestroy(&P));
  PetscFunctionReturn(0);
}

static PetscErrorCode PetscAdd(void *ctx, PetscInt n, const PetscInt eqs[], const PetscReal Ke[], const PetscReal Me[])
{
  CmsModel model = (CmsModel)ctx;

  PetscFunctionBeginUser;
  PetscCall(MatSetValues(model->K, n, eqs, n, eqs, Ke, ADD_VALUES));
  PetscCall(MatSetValues(model->M, n, eqs, n, eqs, Me, ADD_VALUES));
  PetscFunctionReturn(0);
}

/* Kernel matrices of element e (kernel DOF order, Ke may be NULL); mass of the element. */
PetscErrorCode CmsModelElementMatrices(CmsModel model, PetscInt e, PetscReal Ke[], PetscReal Me[], PetscReal *mass)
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
        if (Ke) Ke[i * nk + j] = 0;
        Me[i * nk + j] = M6[i * 6 + j];
      }
    *mass = p->m;
  } break;
  case CMS_ELEM_RBE3: { /* constraint rows lag_scale (u_s - sum_d C_d u_d) = 0 and their transposes */
    const CmsSpider *sp = &model->spiders[model->elem_mat[e]];
    PetscReal        a  = sp->lag_scale, C[18];
    for (PetscInt i = 0; i < nk * nk; i++) Me[i] = 0;
    *mass = 0;
    if (!Ke) break;
    for (PetscInt i = 0; i < nk * nk; i++) Ke[i] = 0;
    if (nk == 12) /* (reference node, multipliers) */
      for (PetscInt k = 0; k < 6; k++) Ke[k * 12 + 6 + k] = Ke[(6 + k) * 12 + k] = a;
    else { /* (group node d: u_d, multipliers), weight in the multiplier slot */
      const PetscReal r[3] = {x[0] - sp->x[0], x[1] - sp->x[1], x[2] - sp->x[2]};
      CmsElemRbe3Coupling(sp->Ainv, x[3], r, C);
      for (PetscInt k = 0; k < 6; k++)
        for (PetscInt c = 0; c < 3; c++) Ke[c * 9 + 3 + k] = Ke[(3 + k) * 9 + c] = -a * C[3 * k + c];
    }
  } break;
  default: {
    PetscReal vol;
    PetscCall(CmsElemSolidMatrices(model->elem_type[e], x, &model->mat[model->elem_mat[e]], Ke, Me, &vol));
    *mass = model->mat[model->elem_mat[e]].rho * vol;
  }
  }
  PetscFunctionReturn(0);
}

/* Elements in the order of their smallest equation: consecutive elements share rows, so the
   rows they add to stay in cache (the element order of the mesh scatters them). */
static PetscErrorCode ElementOrder(CmsModel model, PetscInt **order)
{
  PetscInt *key;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(model->nelems, order));
  PetscCall(PetscMalloc1(model->nelems, &key));
  for (PetscInt e = 0; e < model->nelems; e++) {
    key[e] = PETSC_MAX_INT;
    for (PetscInt k = model->elem_gptr[e]; k < model->elem_gptr[e + 1]; k++)
      if (model->elem_geq[k] >= 0) key[e] = PetscMin(key[e], model->elem_geq[k]);
    (*order)[e] = e;
  }
  PetscCall(PetscSortIntWithArray(model->nelems, key, *order));
  PetscCall(PetscFree(key));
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

/* The ordering anchors of K (src/solvers/vertex_order.c): for every equation of a mid-edge node
   of a quadratic solid owned here, the equations of the same component at the two ends of its
   edge (-1 where an end is fixed or dependent); -1 for every other equation. */
static PetscErrorCode SetOrderingAnchors(CmsModel model)
{
  PetscInt *anc;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(2 * model->neq + 1, &anc));
  for (PetscInt k = 0; k < 2 * model->neq; k++) anc[k] = -1;
  for (PetscInt e = 0; e < model->nelems; e++) {
    PetscInt        first, nmid, nen = model->elem_ptr[e + 1] - model->elem_ptr[e], kc;
    const PetscInt(*ends)[2], *eq = &model->elem_keq[model->elem_kptr[e]];

    PetscCall(CmsElemMidEdgeNodes(model->elem_type[e], &first, &nmid, &ends));
    if (!nmid || first + nmid > nen) continue;
    kc = (model->elem_kptr[e + 1] - model->elem_kptr[e]) / nen;
    for (PetscInt k = 0; k < nmid; k++)
      for (PetscInt c = 0; c < kc; c++) {
        PetscInt r = eq[(first + k) * kc + c] - model->eq_start;
        if (eq[(first + k) * kc + c] < 0 || r < 0 || r >= model->neq) continue;
        for (PetscInt t = 0; t < 2; t++) {
          PetscInt a       = eq[ends[k][t] * kc + c];
          anc[2 * r + t] = a >= 0 ? a : -1;
        }
      }
  }
  PetscCall(CmsMatSetOrderingAnchors(model->K, anc));
  PetscCall(PetscFree(anc));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelAssemble(CmsModel model, CmsTimer *timer)
{
  PetscReal     *Ke, *Me, *T, *W, *Kg, *Mg;
  PetscReal      mass = 0;
  PetscErrorCode fail = 0;
  PetscInt       fail_tag = -1, *order;
  CmsAsmCsr      csr       = NULL;
  AddElementFn   add;
  void          *ctx;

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
  /* exact nonzero pattern from every element's assembled DOF list */
  PetscCall(PetscLogEventBegin(CMS_EVENT_PATTERN, 0, 0, 0, 0));
  if (model->assembly == CMS_ASSEMBLY_PETSC) {
    PetscCall(PetscPattern(model, Kg));
    add = PetscAdd;
    ctx = model;
  } else {
    PetscCall(CmsAsmCsrCreate(model, &csr));
    add = CmsAsmCsrAdd;
    ctx = csr;
  }
  PetscCall(PetscLogEventEnd(CMS_EVENT_PATTERN, 0, 0, 0, 0));

  /* An element failure (inverted element, bad section) is recorded and made collective before
     the assembly so that no rank waits forever in the exchange of the off-rank entries. */
  PetscCall(ElementOrder(model, &order));
  for (PetscInt i = 0; i < model->nelems && !fail; i++) {
    PetscInt        e  = order[i];
    PetscInt        nk = model->elem_kptr[e + 1] - model->elem_kptr[e], ng = model->elem_gptr[e + 1] - model->elem_gptr[e];
    const PetscInt *eqs = &model->elem_geq[model->elem_gptr[e]];
    PetscBool       has_dep = PETSC_FALSE;
    PetscReal       me = 0;

    PetscCall(PetscLogEventBegin(CMS_EVENT_ELEMENT, 0, 0, 0, 0));
    fail = CmsModelElementMatrices(model, e, Ke, Me, &me);
    PetscCall(PetscLogEventEnd(CMS_EVENT_ELEMENT, 0, 0, 0, 0));
    if (fail) {
      /* printed now: another rank may abort the job as soon as the failure is collective */
      PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "flexcms: element %" PetscInt_FMT " (%s) of mesh %s is invalid (see above)\n", model->elem_id[e], CmsElemTypeNames[model->elem_type[e]], model->mesh_path));
      fail_tag = model->elem_id[e];
      break;
    }
    mass += me;
    for (PetscInt a = model->elem_ptr[e]; a < model->elem_ptr[e + 1]; a++) has_dep = (PetscBool)(has_dep || model->elem_dep[a] >= 0);
    PetscCall(PetscLogEventBegin(CMS_EVENT_INSERT, 0, 0, 0, 0));
    if (has_dep) {
      PetscCall(CmsModelElementTransform(model, e, nk, ng, T));
      Congruence(nk, ng, T, Ke, W, Kg);
      Congruence(nk, ng, T, Me, W, Mg);
      PetscCall(add(ctx, ng, eqs, Kg, Mg));
    } else PetscCall(add(ctx, nk, eqs, Ke, Me));
    PetscCall(PetscLogEventEnd(CMS_EVENT_INSERT, 0, 0, 0, 0));
  }
  PetscCall(PetscFree(order));
  {
    PetscInt loc[2] = {(PetscInt)fail, fail_tag}, all[2];
    PetscCallMPI(MPI_Allreduce(loc, all, 2, MPIU_INT, MPI_MAX, model->comm));
    if (all[0]) {
      PetscCall(CmsAsmCsrDestroy(&csr));
      PetscCall(PetscFree6(Ke, Me, T, W, Kg, Mg));
      SETERRQ(model->comm, (PetscErrorCode)all[0], "assembly failed: element %" PetscInt_FMT " of mesh %s is invalid (see above)", all[1], model->mesh_path);
    }
  }
  PetscCall(PetscLogEventBegin(CMS_EVENT_INSERT, 0, 0, 0, 0));
  if (csr) {
    PetscCall(CmsAsmCsrFinish(csr, model, &model->K, &model->M));
    PetscCall(CmsAsmCsrDestroy(&csr));
    PetscCall(MatSetOption(model->K, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  } else {
    PetscCall(MatAssemblyBegin(model->K, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyBegin(model->M, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(model->K, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(model->M, MAT_FINAL_ASSEMBLY));
  }
  PetscCall(PetscLogEventEnd(CMS_EVENT_INSERT, 0, 0, 0, 0));
  PetscCall(PetscObjectSetName((PetscObject)model->K, "K"));
  PetscCall(PetscObjectSetName((PetscObject)model->M, "M"));
  PetscCall(MatSetOption(model->M, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(MatSetOption(model->K, MAT_SYMMETRIC, PETSC_TRUE));
  PetscCall(MatSetOption(model->M, MAT_SYMMETRIC, PETSC_TRUE));
  PetscCall(MatSetOption(model->K, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
  PetscCall(MatSetOption(model->M, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
  PetscCallMPI(MPI_Allreduce(&mass, &model->mass_total, 1, MPIU_REAL, MPIU_SUM, model->comm));
  PetscCall(PetscFree6(Ke, Me, T, W, Kg, Mg));
  PetscCall(SetOrderingAnchors(model));
  PetscCall(CmsStagePop(timer));
  PetscFunctionReturn(0);
}
