/* The eigenproblems of a reduction through SLEPc's EPS on the shared factorization: the EPS is
   created with the options (so they are checked before any work), given the problem once the
   factorization exists, solved, and its eigenpairs taken out. */
#include "cms_eigen.h"

static PetscBool CmsEigenRegistered = PETSC_FALSE;

PetscErrorCode CmsEigenRegister(void)
{
  PetscFunctionBeginUser;
  if (CmsEigenRegistered) PetscFunctionReturn(0);
  CmsEigenRegistered = PETSC_TRUE;
  PetscCall(EPSRegister(EPSBLOCKLANCZOS, EPSCreate_BlockLanczos));
  PetscFunctionReturn(0);
}

/* What CmsEigenSetProblem records for CmsEigenSolve (composed on the EPS). */
typedef struct {
  CmsFactor f;
  PetscReal sigma;
  PetscInt  nev;
} EigenProblem;

static PetscErrorCode EigenProblemDestroy(void *ctx)
{
  EigenProblem *p = (EigenProblem *)ctx;

  PetscFunctionBeginUser;
  PetscCall(CmsFactorDestroy(&p->f));
  PetscCall(PetscFree(p));
  PetscFunctionReturn(0);
}

/* Progress of SLEPc's own types (blocklanczos reports its own). */
typedef struct {
  PetscInt nev, last;
} MonitorCtx;

static PetscErrorCode EigenMonitor(EPS eps, PetscInt its, PetscInt nconv, PetscScalar *eigr, PetscScalar *eigi, PetscReal *errest, PetscInt nest, void *ctx)
{
  MonitorCtx *m = (MonitorCtx *)ctx;
  const char *prefix;

  PetscFunctionBeginUser;
  (void)eigr;
  (void)eigi;
  (void)errest;
  (void)nest;
  if (nconv > m->last) {
    PetscCall(EPSGetOptionsPrefix(eps, &prefix));
    PetscCall(CmsProgress(PetscObjectComm((PetscObject)eps), "%s: %" PetscInt_FMT "/%" PetscInt_FMT " modes converged (restart %" PetscInt_FMT ")", prefix ? prefix : "", PetscMin(nconv, m->nev), m->nev, its));
    m->last = nconv;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode MonitorDestroy(void **ctx)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(*ctx));
  PetscFunctionReturn(0);
}

/* The numbers SLEPc would reject with a message naming neither option nor value. */
static PetscErrorCode CheckNumericOptions(MPI_Comm comm, const char prefix[])
{
  static const char *const ints[] = {"eps_ncv", "eps_mpd", "eps_max_it"};
  char                     opt[128];
  PetscBool                set;

  PetscFunctionBeginUser;
  for (size_t k = 0; k < PETSC_STATIC_ARRAY_LENGTH(ints); k++) {
    PetscInt v;
    PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%s%s", prefix, ints[k]));
    PetscCall(CmsOptionsCheckInt(comm, prefix, ints[k], -PETSC_MAX_INT, PETSC_MAX_INT));
    PetscCall(PetscOptionsGetInt(NULL, NULL, opt, &v, &set));
    PetscCheck(!set || v > 0, comm, PETSC_ERR_USER_INPUT, "%s %" PetscInt_FMT ": must be positive", opt, v);
  }
  {
    PetscReal tol;
    PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%seps_tol", prefix));
    PetscCall(PetscOptionsGetReal(NULL, NULL, opt, &tol, &set));
    PetscCheck(!set || (tol > 0 && tol < 1), comm, PETSC_ERR_USER_INPUT, "%s %g: must be in (0, 1)", opt, (double)tol);
  }
  {
    char                type[64];
    PetscErrorCode (*create)(EPS) = NULL;
    PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%seps_type", prefix));
    PetscCall(PetscOptionsGetString(NULL, NULL, opt, type, sizeof(type), &set));
    if (set) PetscCall(PetscFunctionListFind(EPSList, type, &create));
    if (set && !create) {
      char list[512];
      PetscCall(CmsFunctionListNames(EPSList, list, sizeof(list)));
      SETERRQ(comm, PETSC_ERR_USER_INPUT, "%s %s: unknown eigensolver type (available: %s)", opt, type, list);
    }
  }
  PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%seps_nev", prefix));
  PetscCall(PetscOptionsHasName(NULL, NULL, opt, &set));
  PetscCheck(!set, comm, PETSC_ERR_USER_INPUT, "%s: the number of modes is set by -cms_nmodes (or -cms_fmax)", opt);
  PetscFunctionReturn(0);
}

/* What SLEPc's options can ask of an EPS and the block solver does not do (SLEPc would refuse it
   only at the solve, after the factorization, as an internal error): an input error now. */
static PetscErrorCode CheckBlockFeatures(EPS eps, const char prefix[])
{
  MPI_Comm      comm = PetscObjectComm((PetscObject)eps);
  PetscBool     block, two, trivial;
  EPSExtraction ex;
  EPSBalance    bal;
  EPSConv       conv;
  EPSStop       stop;
  RG            rg;

  PetscFunctionBeginUser;
  PetscCall(PetscObjectTypeCompare((PetscObject)eps, EPSBLOCKLANCZOS, &block));
  if (!block) PetscFunctionReturn(0);
  PetscCall(EPSGetExtraction(eps, &ex));
  PetscCheck(ex == EPS_RITZ, comm, PETSC_ERR_USER_INPUT, "-%seps_type blocklanczos uses Rayleigh-Ritz extraction only: -%seps_refined, -%seps_harmonic and the other extraction options cannot be given", prefix, prefix, prefix);
  PetscCall(EPSGetBalance(eps, &bal, NULL, NULL));
  PetscCheck(bal == EPS_BALANCE_NONE, comm, PETSC_ERR_USER_INPUT, "-%seps_type blocklanczos does no balancing: -%seps_balance cannot be given", prefix, prefix);
  PetscCall(EPSGetTwoSided(eps, &two));
  PetscCheck(!two, comm, PETSC_ERR_USER_INPUT, "-%seps_type blocklanczos computes no left eigenvectors: -%seps_two_sided cannot be given", prefix, prefix);
  PetscCall(EPSGetConvergenceTest(eps, &conv));
  PetscCheck(conv == EPS_CONV_REL, comm, PETSC_ERR_USER_INPUT, "-%seps_type blocklanczos has its own relative convergence test: -%seps_conv_abs, -%seps_conv_norm and -%seps_conv_user cannot be given", prefix, prefix, prefix, prefix);
  PetscCall(EPSGetStoppingTest(eps, &stop));
  PetscCheck(stop == EPS_STOP_BASIC, comm, PETSC_ERR_USER_INPUT, "-%seps_type blocklanczos has its own stopping test: -%seps_stop_user cannot be given", prefix, prefix);
  PetscCall(EPSGetRG(eps, &rg));
  PetscCall(RGIsTrivial(rg, &trivial));
  PetscCheck(trivial, comm, PETSC_ERR_USER_INPUT, "-%seps_type blocklanczos does no region filtering: the -%srg_* options cannot be given", prefix, prefix);
  PetscFunctionReturn(0);
}

PetscErrorCode CmsEigenCreate(MPI_Comm comm, const char prefix[], EPS *eps)
{
  ST st;

  PetscFunctionBeginUser;
  PetscCall(CmsEigenRegister());
  PetscCall(CheckNumericOptions(comm, prefix));
  PetscCall(EPSCreate(comm, eps));
  PetscCall(EPSSetOptionsPrefix(*eps, prefix));
  PetscCall(EPSSetProblemType(*eps, EPS_GHEP));
  PetscCall(EPSSetType(*eps, EPSBLOCKLANCZOS));
  PetscCall(EPSSetWhichEigenpairs(*eps, EPS_TARGET_MAGNITUDE));
  PetscCall(EPSSetTarget(*eps, 0.0));
  PetscCall(EPSGetST(*eps, &st));
  PetscCall(STSetType(st, STSINVERT));
  PetscCall(STSetShift(st, 0.0));
  PetscCall(EPSSetFromOptions(*eps));
  PetscCall(CheckBlockFeatures(*eps, prefix));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsEigenSetProblem(EPS eps, CmsFactor f, Mat B, PetscReal sigma, PetscInt nev, Mat D)
{
  ST             st;
  KSP            ksp;
  Mat            A;
  PetscInt       ndefl = 0, nev0, ncv, mpd, N;
  PetscBool      block;
  EigenProblem  *p;
  PetscContainer c;

  PetscFunctionBeginUser;
  PetscCall(CmsFactorGetKSP(f, &ksp));
  PetscCall(CmsFactorGetOperator(f, &A));
  PetscCall(EPSSetOperators(eps, A, B));
  PetscCall(EPSGetST(eps, &st));
  PetscCall(STSetKSP(st, ksp));
  if (D) PetscCall(MatGetSize(D, NULL, &ndefl));
  PetscCall(MatGetSize(B, &N, NULL));
  PetscCall(PetscObjectTypeCompare((PetscObject)eps, EPSBLOCKLANCZOS, &block));
  PetscCall(EPSGetDimensions(eps, &nev0, &ncv, &mpd));
  /* three guard pairs beyond the wanted ones for SLEPc's single-vector types: they find the
     copies of an exactly multiple eigenvalue only through rounding, and one at the end of the
     wanted range can be missed when the iteration stops as soon as nev pairs converged */
  PetscCall(EPSSetDimensions(eps, block ? nev : PetscMin(nev + 3, N - ndefl), ncv, mpd));
  if (ndefl) {
    Vec *v;
    PetscCall(CmsDenseColumnsToVecs(D, ndefl, &v));
    PetscCall(EPSSetDeflationSpace(eps, ndefl, v));
    for (PetscInt j = 0; j < ndefl; j++) PetscCall(VecDestroy(&v[j]));
    PetscCall(PetscFree(v));
  }
  if (block) {
    PetscInt nlag;
    PetscCall(CmsFactorGetMultipliers(f, &nlag));
    PetscCall(EPSBlockLanczosSetSaddlePoint(eps, (PetscBool)(nlag > 0)));
    PetscCall(EPSBlockLanczosSetOriginShift(eps, sigma));
  } else {
    MonitorCtx *m;
    PetscCall(PetscNew(&m));
    m->nev = nev;
    PetscCall(EPSMonitorSet(eps, EigenMonitor, m, MonitorDestroy));
  }
  PetscCall(PetscNew(&p));
  p->f     = f;
  p->sigma = sigma;
  p->nev   = nev;
  PetscCall(PetscObjectReference((PetscObject)f));
  PetscCall(PetscContainerCreate(PetscObjectComm((PetscObject)eps), &c));
  PetscCall(PetscContainerSetPointer(c, p));
  PetscCall(PetscContainerSetUserDestroy(c, EigenProblemDestroy));
  PetscCall(PetscObjectCompose((PetscObject)eps, "CmsEigenProblem", (PetscObject)c));
  PetscCall(PetscContainerDestroy(&c));
  PetscFunctionReturn(0);
}

/* The relative residuals ||A x - mu B x|| / (max(|lambda|, |sigma|) ||B x||) of the eigenpairs
   of another EPS type than blocklanczos, as the block solver defines them (A x - mu B x =
   K x - lambda M x). SLEPc's EPSComputeError(EPS_ERROR_RELATIVE) divides by |mu| ||x||_2 instead:
   for B-normalized x that ratio carries the unit of B (mass), grows as L^3 with the length unit
   of the mesh and is no test of convergence. */
static PetscErrorCode TrueResiduals(EPS eps, PetscReal sigma, CmsEigenResult *res)
{
  Mat                A, B, AX, BX;
  const PetscScalar *ax, *bx;
  PetscReal         *acc;
  PetscInt           n, lda, ldb, nev = res->nconv;

  PetscFunctionBeginUser;
  PetscCall(EPSGetOperators(eps, &A, &B));
  PetscCall(CmsMatMatMult(A, res->V, MAT_INITIAL_MATRIX, &AX));
  PetscCall(CmsMatMatMult(B, res->V, MAT_INITIAL_MATRIX, &BX));
  PetscCall(MatGetLocalSize(res->V, &n, NULL));
  PetscCall(PetscCalloc1(2 * PetscMax(nev, 1), &acc));
  PetscCall(MatDenseGetLDA(AX, &lda));
  PetscCall(MatDenseGetLDA(BX, &ldb));
  PetscCall(MatDenseGetArrayRead(AX, &ax));
  PetscCall(MatDenseGetArrayRead(BX, &bx));
  for (PetscInt j = 0; j < nev; j++) {
    PetscReal mu = res->lambda[j] - sigma;
    for (PetscInt i = 0; i < n; i++) {
      PetscReal r = PetscRealPart(ax[i + j * lda]) - mu * PetscRealPart(bx[i + j * ldb]);
      acc[2 * j] += r * r;
      acc[2 * j + 1] += PetscSqr(PetscRealPart(bx[i + j * ldb]));
    }
  }
  PetscCall(MatDenseRestoreArrayRead(AX, &ax));
  PetscCall(MatDenseRestoreArrayRead(BX, &bx));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, acc, (PetscMPIInt)(2 * nev), MPIU_REAL, MPIU_SUM, PetscObjectComm((PetscObject)eps)));
  for (PetscInt j = 0; j < nev; j++) {
    PetscReal scale = PetscMax(PetscAbsReal(res->lambda[j]), PetscAbsReal(sigma)) * PetscSqrtReal(acc[2 * j + 1]);
    res->resid[j]   = scale > 0 ? PetscSqrtReal(acc[2 * j]) / scale : (acc[2 * j] > 0 ? PETSC_MAX_REAL : 0.0);
  }
  PetscCall(PetscFree(acc));
  PetscCall(MatDestroy(&AX));
  PetscCall(MatDestroy(&BX));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsEigenSolve(EPS eps, CmsEigenResult *res)
{
  MPI_Comm       comm = PetscObjectComm((PetscObject)eps);
  PetscContainer c    = NULL;
  EigenProblem  *p;
  const char    *prefix;
  PetscInt       nconv, n, N;
  PetscBool      block;
  Mat            B;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(res, sizeof(*res)));
  PetscCall(PetscObjectQuery((PetscObject)eps, "CmsEigenProblem", (PetscObject *)&c));
  PetscCheck(c, comm, PETSC_ERR_ORDER, "call CmsEigenSetProblem() first");
  PetscCall(PetscContainerGetPointer(c, (void **)&p));
  PetscCall(EPSGetOptionsPrefix(eps, &prefix));
  if (!prefix) prefix = "";
  PetscCall(EPSSolve(eps));
  PetscCall(CmsFactorCheckIntact(p->f));
  PetscCall(EPSGetConverged(eps, &nconv));
  PetscCall(EPSGetIterationNumber(eps, &res->its));
  PetscCheck(nconv >= p->nev, comm, PETSC_ERR_NOT_CONVERGED, "eigensolver %s: only %" PetscInt_FMT " of %" PetscInt_FMT " modes converged in %" PetscInt_FMT " restarts (raise -%seps_max_it or -%seps_ncv)", prefix, nconv, p->nev, res->its, prefix, prefix);
  PetscCall(PetscObjectTypeCompare((PetscObject)eps, EPSBLOCKLANCZOS, &block));
  PetscCall(EPSGetOperators(eps, NULL, &B));
  PetscCall(MatGetSize(B, &N, NULL));
  PetscCall(MatGetLocalSize(B, &n, NULL));
  res->nconv = p->nev;
  PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, p->nev, NULL, &res->V));
  PetscCall(PetscMalloc2(p->nev, &res->lambda, p->nev, &res->resid));
  for (PetscInt i = 0; i < p->nev; i++) {
    PetscScalar mu;
    Vec         x;

    PetscCall(MatDenseGetColumnVecWrite(res->V, i, &x));
    PetscCall(EPSGetEigenpair(eps, i, &mu, NULL, x, NULL));
    PetscCall(MatDenseRestoreColumnVecWrite(res->V, i, &x));
    /* the block solver's error estimates are its true relative residuals */
    if (block) PetscCall(EPSGetErrorEstimate(eps, i, &res->resid[i]));
    res->lambda[i] = PetscRealPart(mu) + p->sigma;
  }
  if (!block) PetscCall(TrueResiduals(eps, p->sigma, res));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsEigenResultDestroy(CmsEigenResult *res)
{
  PetscFunctionBeginUser;
  PetscCall(MatDestroy(&res->V));
  PetscCall(PetscFree2(res->lambda, res->resid));
  PetscFunctionReturn(0);
}
