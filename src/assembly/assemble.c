/* Parallel assembly of the stiffness K and consistent mass M on the free DOFs (solids, beams,
   shells, point masses, RBE3 rows). Elements touching
   RBE2 spiders are transformed first (K_e <- T^T K_e T), which eliminates the dependent nodes
   exactly. Two independent assemblies (-cms_assembly): csr (default, csr.c) builds the exact
   CSR pattern and values itself and creates the matrices in one step; petsc preallocates
   exactly from the element patterns (MATPREALLOCATOR) and adds with MatSetValues. */
#include "assembly.h"

/* The model as the assembly reads it. */
typedef struct {
  MPI_Comm          comm;
  CmsModelElements  el;
  CmsModelEquations eqs;
  CmsModelInfo      info;
  Mat               K, M;
} Asm;

static PetscLogEvent CMS_EVENT_ELEMENT = 0, CMS_EVENT_PATTERN = 0, CMS_EVENT_INSERT = 0;

typedef PetscErrorCode (*AddElementFn)(void *, PetscInt, const PetscInt[], const PetscReal[], const PetscReal[]);

/* -cms_assembly petsc: the pattern through MATPREALLOCATOR, K and M preallocated exactly. */
static PetscErrorCode PetscPattern(Asm *a, PetscReal Kg[])
{
  Mat P;

  PetscFunctionBeginUser;
  PetscCall(MatCreate(a->comm, &P));
  PetscCall(MatSetSizes(P, a->eqs.n, a->eqs.n, a->eqs.nglobal, a->eqs.nglobal));
  PetscCall(MatSetType(P, MATPREALLOCATOR));
  PetscCall(MatSetUp(P));
  PetscCall(PetscArrayzero(Kg, CMS_GEN_MAX * CMS_GEN_MAX));
  for (PetscInt e = 0; e < a->el.n; e++) {
    PetscInt        ng  = a->el.gptr[e + 1] - a->el.gptr[e];
    const PetscInt *eqs = &a->el.geq[a->el.gptr[e]];
    PetscCall(MatSetValues(P, ng, eqs, ng, eqs, Kg, INSERT_VALUES));
  }
  PetscCall(MatAssemblyBegin(P, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(P, MAT_FINAL_ASSEMBLY));
  PetscCall(MatCreate(a->comm, &a->K));
  PetscCall(MatSetSizes(a->K, a->eqs.n, a->eqs.n, a->eqs.nglobal, a->eqs.nglobal));
  PetscCall(MatSetType(a->K, MATAIJ));
  PetscCall(MatPreallocatorPreallocate(P, PETSC_TRUE, a->K));
  PetscCall(MatSetOption(a->K, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(MatDuplicate(a->K, MAT_DO_NOT_COPY_VALUES, &a->M));
  PetscCall(MatDestroy(&P));
  PetscFunctionReturn(0);
}

static PetscErrorCode PetscAdd(void *ctx, PetscInt n, const PetscInt eqs[], const PetscReal Ke[], const PetscReal Me[])
{
  Asm *a = (Asm *)ctx;

  PetscFunctionBeginUser;
  PetscCall(MatSetValues(a->K, n, eqs, n, eqs, Ke, ADD_VALUES));
  PetscCall(MatSetValues(a->M, n, eqs, n, eqs, Me, ADD_VALUES));
  PetscFunctionReturn(0);
}

/* Kernel matrices of element e (kernel DOF order, Ke may be NULL); mass of the element. */
PetscErrorCode CmsModelElementMatrices(CmsModel model, PetscInt e, PetscReal Ke[], PetscReal Me[], PetscReal *mass)
{
  CmsModelElements el;
  CmsModelParts    parts;
  const PetscReal *x;
  PetscInt         nk;

  PetscFunctionBeginUser;
  PetscCall(CmsModelGetElements(model, &el));
  PetscCall(CmsModelGetParts(model, &parts));
  x  = &el.x[3 * el.ptr[e]];
  nk = el.kptr[e + 1] - el.kptr[e];
  switch (el.type[e]) {
  case CMS_ELEM_BEAM2: {
    const CmsBeamGroup *b   = &parts.beam[el.prop[e]];
    CmsBeamSection      sec = b->sec;
    PetscReal           len, ax[3] = {x[3] - x[0], x[4] - x[1], x[5] - x[2]}, cr;

    /* default orientation (symmetric sections only): global z, or y for a beam along z */
    cr = PetscSqrtReal(PetscSqr(ax[1] * sec.v[2] - ax[2] * sec.v[1]) + PetscSqr(ax[2] * sec.v[0] - ax[0] * sec.v[2]) + PetscSqr(ax[0] * sec.v[1] - ax[1] * sec.v[0]));
    if (!b->has_v && cr < 1e-8 * PetscSqrtReal(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2])) {
      sec.v[0] = 0;
      sec.v[1] = 1;
      sec.v[2] = 0;
    }
    PetscCall(CmsElemBeamMatrices(x, &parts.mat[b->mat], &sec, Ke, Me, &len));
    *mass = parts.mat[b->mat].rho * sec.A * len;
  } break;
  case CMS_ELEM_TRI3:
  case CMS_ELEM_QUAD4: { /* flat shell, 6 DOF per node in global axes (src/elements/shell.c) */
    const CmsShellGroup *sg = &parts.shell[el.prop[e]];
    PetscReal            area;
    PetscCall(CmsElemShellMatrices(el.type[e], x, &parts.mat[sg->mat], &sg->sec, Ke, Me, &area, NULL));
    *mass = parts.mat[sg->mat].rho * sg->sec.t * area;
  } break;
  case CMS_ELEM_POINT: {
    const CmsPointMassGroup *p = &parts.pm[el.prop[e]];
    PetscReal                M6[36];
    PetscCall(CmsElemPointMass(p->m, p->inertia, p->offset, M6));
    for (PetscInt i = 0; i < nk; i++)
      for (PetscInt j = 0; j < nk; j++) {
        if (Ke) Ke[i * nk + j] = 0;
        Me[i * nk + j] = M6[i * 6 + j];
      }
    *mass = p->m;
  } break;
  case CMS_ELEM_RBE3: { /* constraint rows lag_scale (u_s - sum_d C_d u_d) = 0 and their transposes */
    const CmsSpider *sp = &parts.spider[el.prop[e]];
    PetscReal        a  = sp->lag_scale, C[18];
    for (PetscInt i = 0; i < nk * nk; i++) Me[i] = 0;
    *mass = 0;
    if (!Ke) break;
    for (PetscInt i = 0; i < nk * nk; i++) Ke[i] = 0;
    if (nk == 12) /* (reference node, multipliers) */
      for (PetscInt k = 0; k < 6; k++) Ke[k * 12 + 6 + k] = Ke[(6 + k) * 12 + k] = a;
    else { /* (group node d: u_d, multipliers), the component weights in the multipliers' slot */
      const PetscReal r[3] = {x[0] - sp->x[0], x[1] - sp->x[1], x[2] - sp->x[2]};
      CmsElemRbe3CouplingComponents(sp->Ainv, &x[3], r, C);
      for (PetscInt k = 0; k < 6; k++)
        for (PetscInt c = 0; c < 3; c++) Ke[c * 9 + 3 + k] = Ke[(3 + k) * 9 + c] = -a * C[3 * k + c];
    }
  } break;
  default: {
    PetscReal vol;
    PetscCall(CmsElemSolidMatrices(el.type[e], x, &parts.mat[el.prop[e]], Ke, Me, &vol));
    *mass = parts.mat[el.prop[e]].rho * vol;
  }
  }
  PetscFunctionReturn(0);
}

/* Elements in the order of their smallest equation: consecutive elements share rows, so the
   rows they add to stay in cache (the element order of the mesh scatters them). */
static PetscErrorCode ElementOrder(const CmsModelElements *el, PetscInt **order)
{
  PetscInt *key;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(el->n, order));
  PetscCall(PetscMalloc1(el->n, &key));
  for (PetscInt e = 0; e < el->n; e++) {
    key[e] = PETSC_MAX_INT;
    for (PetscInt k = el->gptr[e]; k < el->gptr[e + 1]; k++)
      if (el->geq[k] >= 0) key[e] = PetscMin(key[e], el->geq[k]);
    (*order)[e] = e;
  }
  PetscCall(PetscSortIntWithArray(el->n, key, *order));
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

/* The ordering anchors of K (src/linalg/anchors.c, used by src/factor/impls/mumps/vertex_order.c): for every equation of a mid-edge node
   of a quadratic solid owned here, the equations of the same component at the two ends of its
   edge (-1 where an end is fixed or dependent); -1 for every other equation. */
static PetscErrorCode SetOrderingAnchors(Asm *as)
{
  const CmsModelElements *el = &as->el;
  PetscInt               *anc;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(2 * as->eqs.n + 1, &anc));
  for (PetscInt k = 0; k < 2 * as->eqs.n; k++) anc[k] = -1;
  for (PetscInt e = 0; e < el->n; e++) {
    PetscInt        first, nmid, nen = el->ptr[e + 1] - el->ptr[e], kc;
    const PetscInt(*ends)[2], *eq = &el->keq[el->kptr[e]];

    PetscCall(CmsElemMidEdgeNodes(el->type[e], &first, &nmid, &ends));
    if (!nmid || first + nmid > nen) continue;
    kc = (el->kptr[e + 1] - el->kptr[e]) / nen;
    for (PetscInt k = 0; k < nmid; k++)
      for (PetscInt c = 0; c < kc; c++) {
        PetscInt r = eq[(first + k) * kc + c] - as->eqs.start;
        if (eq[(first + k) * kc + c] < 0 || r < 0 || r >= as->eqs.n) continue;
        for (PetscInt t = 0; t < 2; t++) {
          PetscInt a       = eq[ends[k][t] * kc + c];
          anc[2 * r + t] = a >= 0 ? a : -1;
        }
      }
  }
  PetscCall(CmsMatSetOrderingAnchors(as->K, anc));
  PetscCall(PetscFree(anc));
  PetscFunctionReturn(0);
}

/* Every element's matrices, transformed where it touches RBE2 spiders, added by add(ctx, ...).
   An element failure (inverted element, bad section) is recorded and made collective before the
   exchange of the off-rank entries, so that no rank waits forever in it. */
static PetscErrorCode AssembleElements(CmsModel model, Asm *as, AddElementFn add, void *ctx, PetscReal *mass, PetscInt *fail_tag, PetscErrorCode *fail)
{
  const CmsModelElements *el = &as->el;
  PetscReal              *Ke, *Me, *T, *W, *Kg, *Mg;
  PetscInt               *order;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc6(CMS_ELEM_MAX_DOFS * CMS_ELEM_MAX_DOFS, &Ke, CMS_ELEM_MAX_DOFS * CMS_ELEM_MAX_DOFS, &Me, CMS_ELEM_MAX_DOFS * CMS_GEN_MAX, &T, CMS_ELEM_MAX_DOFS * CMS_GEN_MAX, &W, CMS_GEN_MAX * CMS_GEN_MAX, &Kg, CMS_GEN_MAX * CMS_GEN_MAX, &Mg));
  PetscCall(ElementOrder(el, &order));
  for (PetscInt i = 0; i < el->n && !*fail; i++) {
    PetscInt        e  = order[i];
    PetscInt        nk = el->kptr[e + 1] - el->kptr[e], ng = el->gptr[e + 1] - el->gptr[e];
    const PetscInt *eqs = &el->geq[el->gptr[e]];
    PetscBool       has_dep = PETSC_FALSE;
    PetscReal       me = 0;

    PetscCall(PetscLogEventBegin(CMS_EVENT_ELEMENT, 0, 0, 0, 0));
    *fail = CmsModelElementMatrices(model, e, Ke, Me, &me);
    PetscCall(PetscLogEventEnd(CMS_EVENT_ELEMENT, 0, 0, 0, 0));
    if (*fail) {
      /* printed now: another rank may abort the job as soon as the failure is collective */
      PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "flexcms: element %" PetscInt_FMT " (%s) of mesh %s is invalid (see above)\n", el->id[e], CmsElemTypeNames[el->type[e]], as->info.mesh_path));
      *fail_tag = el->id[e];
      break;
    }
    *mass += me;
    for (PetscInt a = el->ptr[e]; a < el->ptr[e + 1]; a++) has_dep = (PetscBool)(has_dep || el->dep[a] >= 0);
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
  PetscCall(PetscFree6(Ke, Me, T, W, Kg, Mg));
  PetscFunctionReturn(0);
}

/* K and M complete: names, symmetry, no new nonzeros. */
static PetscErrorCode FinishOperators(Asm *as)
{
  PetscFunctionBeginUser;
  PetscCall(PetscObjectSetName((PetscObject)as->K, "K"));
  PetscCall(PetscObjectSetName((PetscObject)as->M, "M"));
  PetscCall(MatSetOption(as->K, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(MatSetOption(as->M, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(MatSetOption(as->K, MAT_SYMMETRIC, PETSC_TRUE));
  PetscCall(MatSetOption(as->M, MAT_SYMMETRIC, PETSC_TRUE));
  PetscCall(MatSetOption(as->K, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
  PetscCall(MatSetOption(as->M, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelAssemble(CmsModel model)
{
  Asm             as;
  CmsAssemblyType type;
  PetscReal       mass = 0, mass_all;
  PetscErrorCode  fail = 0;
  PetscInt        fail_tag = -1;
  CmsAsmCsr       csr      = NULL;
  AddElementFn    add;
  void           *ctx;

  PetscFunctionBeginUser;
  {
    Mat K0;
    PetscCall(CmsModelGetOperators(model, &K0, NULL));
    if (K0) PetscFunctionReturn(0); /* a model read from matrices (-matrices) comes with its operators */
  }
  if (!CMS_EVENT_ELEMENT) {
    PetscCall(PetscLogEventRegister("CmsElemMatrices", MAT_CLASSID, &CMS_EVENT_ELEMENT));
    PetscCall(PetscLogEventRegister("CmsAsmPattern", MAT_CLASSID, &CMS_EVENT_PATTERN));
    PetscCall(PetscLogEventRegister("CmsAsmInsert", MAT_CLASSID, &CMS_EVENT_INSERT));
  }
  PetscCall(CmsLogStagePush(CMS_STAGE_ASSEMBLE));
  PetscCall(PetscMemzero(&as, sizeof(as)));
  PetscCall(CmsModelGetComm(model, &as.comm));
  PetscCall(CmsModelGetElements(model, &as.el));
  PetscCall(CmsModelGetEquations(model, &as.eqs));
  PetscCall(CmsModelGetInfo(model, &as.info));
  PetscCall(CmsModelGetAssemblyType(model, &type));
  /* exact nonzero pattern from every element's assembled DOF list */
  PetscCall(PetscLogEventBegin(CMS_EVENT_PATTERN, 0, 0, 0, 0));
  if (type == CMS_ASSEMBLY_PETSC) {
    PetscReal *Z;
    PetscCall(PetscCalloc1(CMS_GEN_MAX * CMS_GEN_MAX, &Z));
    PetscCall(PetscPattern(&as, Z));
    PetscCall(PetscFree(Z));
    add = PetscAdd;
    ctx = &as;
  } else {
    PetscCall(CmsAsmCsrCreate(as.comm, &as.el, &as.eqs, &csr));
    add = CmsAsmCsrAdd;
    ctx = csr;
  }
  PetscCall(PetscLogEventEnd(CMS_EVENT_PATTERN, 0, 0, 0, 0));
  PetscCall(AssembleElements(model, &as, add, ctx, &mass, &fail_tag, &fail));
  {
    PetscInt loc[2] = {(PetscInt)fail, fail_tag}, all[2];
    PetscCallMPI(MPI_Allreduce(loc, all, 2, MPIU_INT, MPI_MAX, as.comm));
    if (all[0]) {
      PetscCall(CmsAsmCsrDestroy(&csr));
      PetscCall(MatDestroy(&as.K));
      PetscCall(MatDestroy(&as.M));
      PetscCall(CmsLogStagePop());
      SETERRQ(as.comm, (PetscErrorCode)all[0], "assembly failed: element %" PetscInt_FMT " of mesh %s is invalid (see above)", all[1], as.info.mesh_path);
    }
  }
  PetscCall(PetscLogEventBegin(CMS_EVENT_INSERT, 0, 0, 0, 0));
  if (csr) {
    PetscCall(CmsAsmCsrFinish(csr, &as.K, &as.M));
    PetscCall(CmsAsmCsrDestroy(&csr));
  } else {
    PetscCall(MatAssemblyBegin(as.K, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyBegin(as.M, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(as.K, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(as.M, MAT_FINAL_ASSEMBLY));
  }
  PetscCall(PetscLogEventEnd(CMS_EVENT_INSERT, 0, 0, 0, 0));
  PetscCall(FinishOperators(&as));
  PetscCallMPI(MPI_Allreduce(&mass, &mass_all, 1, MPIU_REAL, MPIU_SUM, as.comm));
  PetscCall(SetOrderingAnchors(&as));
  PetscCall(CmsModelSetOperators(model, as.K, as.M, mass_all));
  PetscCall(MatDestroy(&as.K));
  PetscCall(MatDestroy(&as.M));
  PetscCall(CmsLogStagePop());
  PetscFunctionReturn(0);
}
