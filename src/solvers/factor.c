/* The shared factorization: one MUMPS factorization (Cholesky of an SPD matrix, LDL^T of an
   RBE3 saddle point) serves every static solve (constraint modes) and the shift-invert operator
   of the eigensolver. MUMPS is called directly by default (mumps.c), through PETSc's
   MATSOLVERMUMPS with -cms_mumps_interface petsc. */
#include "flexcms.h"
#include <petscblaslapack.h>

/* MUMPS control -<prefix>mat_mumps_<name> = value unless the user gave it. */
static PetscErrorCode MumpsDefault(const char prefix[], const char name[], const char value[])
{
  char      opt[256];
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%smat_mumps_%s", prefix, name));
  PetscCall(PetscOptionsHasName(NULL, NULL, opt, &set));
  if (!set) PetscCall(PetscOptionsSetValue(NULL, opt, value));
  PetscFunctionReturn(0);
}

/* An inertia from MatGetInertia needs MUMPS to keep the root node out of ScaLAPACK
   (ICNTL(13) = 1) and to detect null pivots (ICNTL(24) = 1). */
static PetscErrorCode MumpsInertiaDefaults(const char prefix[])
{
  PetscFunctionBeginUser;
  PetscCall(MumpsDefault(prefix, "icntl_13", "1"));
  PetscCall(MumpsDefault(prefix, "icntl_24", "1"));
  PetscFunctionReturn(0);
}

static PetscErrorCode ShellApply(PC pc, Vec b, Vec x)
{
  CmsMumps           mu;
  const PetscScalar *pb;
  PetscScalar       *px;
  PetscInt           n;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &mu));
  PetscCall(VecGetLocalSize(b, &n));
  PetscCall(VecGetArrayRead(b, &pb));
  PetscCall(VecGetArrayWrite(x, &px));
  PetscCall(CmsMumpsSolveArrays(mu, 1, pb, n, px, n));
  PetscCall(VecRestoreArrayWrite(x, &px));
  PetscCall(VecRestoreArrayRead(b, &pb));
  PetscFunctionReturn(0);
}

static PetscErrorCode ShellMatApply(PC pc, Mat B, Mat X)
{
  CmsMumps mu;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &mu));
  PetscCall(CmsMumpsMatSolve(mu, B, X));
  PetscFunctionReturn(0);
}

/* The factored matrix of PETSc's interface if MUMPS made it, else NULL (another solver behind it,
   -factor_pc_factor_mat_solver_type). */
static PetscErrorCode PetscMumpsFactor(KSP ksp, Mat *F)
{
  PC            pc;
  MatSolverType type;
  PetscBool     mumps;

  PetscFunctionBeginUser;
  *F = NULL;
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCFactorGetMatSolverType(pc, &type));
  PetscCall(PetscStrcmp(type, MATSOLVERMUMPS, &mumps));
  if (mumps) PetscCall(PCFactorGetMatrix(pc, F));
  PetscFunctionReturn(0);
}

/* The ordering PETSc's MUMPS factorization used against the one asked for. */
static PetscErrorCode PetscMumpsCheckOrdering(KSP ksp, const char prefix[])
{
  Mat      F;
  PetscInt used, analysis;

  PetscFunctionBeginUser;
  PetscCall(PetscMumpsFactor(ksp, &F));
  if (!F) PetscFunctionReturn(0);
  PetscCall(MatMumpsGetInfog(F, 7, &used));
  PetscCall(MatMumpsGetInfog(F, 32, &analysis));
  PetscCall(CmsMumpsCheckOrdering(PetscObjectComm((PetscObject)ksp), prefix, used, analysis));
  PetscFunctionReturn(0);
}

/* The factorization through PETSc's MATSOLVERMUMPS (-cms_mumps_interface petsc). */
static PetscErrorCode FactorPetsc(CmsFactor *f, const char prefix[])
{
  PC pc;

  PetscFunctionBeginUser;
  PetscCall(CmsMumpsCheckOptions(PetscObjectComm((PetscObject)f->A), prefix, PETSC_FALSE));
  PetscCall(KSPGetPC(f->ksp, &pc));
  PetscCall(PCSetType(pc, PCCHOLESKY));
  PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
  PetscCall(KSPSetErrorIfNotConverged(f->ksp, PETSC_TRUE));
  /* default ordering: PORD (ICNTL(7) = 4), the least fill and fastest factorization among the
     orderings of Debian's MUMPS on the benchmark part (bench/README.md); an option overrides it */
  PetscCall(MumpsDefault(prefix, "icntl_7", "4"));
  PetscCall(KSPSetFromOptions(f->ksp));
  PetscCall(KSPSetUp(f->ksp));
  PetscCall(PetscMumpsCheckOrdering(f->ksp, prefix));
  {
    Mat            F;
    MatFactorError err;
    PetscCall(PCFactorGetMatrix(pc, &F));
    PetscCall(MatFactorGetError(F, &err));
    PetscCheck(err == MAT_FACTOR_NOERROR, PetscObjectComm((PetscObject)f->A), PETSC_ERR_MAT_CH_ZRPVT, "factorization of %s failed (MatFactorError %d): the model is singular or not positive definite (free or under-supported part, or a mechanism)", prefix, (int)err);
  }
  PetscFunctionReturn(0);
}

/* MUMPS called directly (the default): METIS nested dissection on every rank count, block
   solves without per-call set-up; the KSP is a shell around it for SLEPc and KSPMatSolve. */
static PetscErrorCode FactorDirect(CmsFactor *f, const char prefix[])
{
  PC pc;

  PetscFunctionBeginUser;
  PetscCall(CmsMumpsCreate(f->A, prefix, f->nlag ? PETSC_FALSE : PETSC_TRUE, &f->mumps));
  PetscCall(KSPGetPC(f->ksp, &pc));
  PetscCall(PCSetType(pc, PCSHELL));
  PetscCall(PCShellSetContext(pc, f->mumps));
  PetscCall(PCShellSetApply(pc, ShellApply));
  PetscCall(PCShellSetMatApply(pc, ShellMatApply));
  PetscCall(PCShellSetName(pc, "MUMPS (flexcms' direct interface)"));
  PetscCall(KSPSetUp(f->ksp));
  PetscFunctionReturn(0);
}

/* -cms_mumps_interface direct|petsc: whether MUMPS is called directly (the default). */
static PetscErrorCode MumpsDirect(PetscBool *direct)
{
  static const char *const ifaces[] = {"direct", "petsc", "CmsMumpsInterface", "CMS_MUMPS_", NULL};
  PetscInt                 iface    = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsGetEList(NULL, NULL, "-cms_mumps_interface", ifaces, 2, &iface, NULL));
  *direct = (PetscBool)(iface == 0);
  PetscFunctionReturn(0);
}

/* The options of the factorizations with this prefix, checked when the run starts, before the
   mesh is read: the interface and the MUMPS controls (CmsMumpsCheckOptions). */
PetscErrorCode CmsFactorCheckOptions(MPI_Comm comm, const char prefix[])
{
  PetscBool direct;

  PetscFunctionBeginUser;
  PetscCall(MumpsDirect(&direct));
  PetscCall(CmsMumpsCheckOptions(comm, prefix, direct));
  PetscFunctionReturn(0);
}

/* MUMPS' statistics of the factorization, the same on every rank: flops (all ranks, from RINFOG,
   and the busiest rank's), entries in the factors (INFOG: global on every rank); from either
   interface, none for another solver behind PETSc's. */
static PetscErrorCode FactorStats(CmsFactor *f)
{
  MPI_Comm  comm = PetscObjectComm((PetscObject)f->A);
  PetscReal local = 0;

  PetscFunctionBeginUser;
  f->times.stats = PETSC_FALSE;
  if (f->mumps) {
    PetscCall(CmsMumpsGetStats(f->mumps, &f->times.entries, &f->times.flops, &local, NULL));
  } else {
    Mat      F;
    PetscInt e;

    PetscCall(PetscMumpsFactor(f->ksp, &F));
    if (!F) PetscFunctionReturn(0);
    PetscCall(MatMumpsGetRinfog(F, 3, &f->times.flops));
    PetscCall(MatMumpsGetRinfo(F, 3, &local));
    PetscCall(MatMumpsGetInfog(F, 29, &e));
    f->times.entries = CmsMumpsEntries(e);
  }
  PetscCallMPI(MPIU_Allreduce(&local, &f->times.flops_busiest, 1, MPIU_REAL, MPIU_MAX, comm));
  f->times.stats = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsFactorCreate(Mat A, const char prefix[], PetscInt nlag, CmsTimer *timer, CmsFactor *f)
{
  PetscBool      direct;
  PetscLogDouble t0, t1;

  PetscFunctionBeginUser;
  PetscCall(CmsOrderingRegister());
  PetscCall(PetscMemzero(f, sizeof(*f)));
  PetscCall(MumpsDirect(&direct));
  PetscCall(CmsStagePush(timer, CMS_STAGE_FACTOR));
  f->A    = A;
  f->nlag = nlag;
  PetscCall(PetscObjectReference((PetscObject)A));
  PetscCall(MatSetOption(A, MAT_SYMMETRIC, PETSC_TRUE));
  /* SPD: Cholesky without pivoting (MUMPS SYM = 1); with RBE3 multipliers the matrix is a
     saddle point: LDL^T with pivoting (SYM = 2), and its inertia must be exactly nlag negative
     pivots (positive definite on the constraint space) */
  PetscCall(MatSetOption(A, MAT_SPD, nlag ? PETSC_FALSE : PETSC_TRUE));
  if (nlag) PetscCall(MumpsInertiaDefaults(prefix));
  PetscCall(KSPCreate(PetscObjectComm((PetscObject)A), &f->ksp));
  PetscCall(KSPSetOptionsPrefix(f->ksp, prefix));
  PetscCall(KSPSetOperators(f->ksp, A, A));
  PetscCall(KSPSetType(f->ksp, KSPPREONLY));
  PetscCall(PetscTime(&t0));
  if (direct) PetscCall(FactorDirect(f, prefix));
  else PetscCall(FactorPetsc(f, prefix));
  PetscCall(PetscTime(&t1));
  if (nlag) {
    PetscInt nneg, nzero;

    if (f->mumps) PetscCall(CmsMumpsGetInertia(f->mumps, &nneg, &nzero));
    else {
      PC       pc;
      Mat      F;
      PetscInt npos;

      PetscCall(KSPGetPC(f->ksp, &pc));
      PetscCall(PCFactorGetMatrix(pc, &F));
      PetscCall(MatGetInertia(F, &nneg, &nzero, &npos));
    }
    PetscCheck(nzero == 0 && nneg == nlag, PetscObjectComm((PetscObject)A), PETSC_ERR_MAT_CH_ZRPVT, "factorization of %s: the model is singular or not positive definite on its RBE3 constraints (%" PetscInt_FMT " negative and %" PetscInt_FMT " zero pivots, expected %" PetscInt_FMT " and 0): a free or under-supported part, a mechanism, or dependent RBE3 constraints", prefix, nneg, nzero, nlag);
  }
  PetscCall(FactorStats(f));
  { /* rank 0's times on every rank (the summary prints them, the ranks write the same attributes);
       with the direct interface also its two phases, sub-intervals of [t0, t1] */
    PetscLogDouble t[3] = {t1 - t0, 0, 0};

    if (f->mumps) PetscCall(CmsMumpsGetTimes(f->mumps, &t[1], &t[2]));
    PetscCallMPI(MPI_Bcast(t, 3, MPI_DOUBLE, 0, PetscObjectComm((PetscObject)A)));
    f->times.n        = 1;
    f->times.total    = t[0];
    f->times.phases   = (PetscBool)(f->mumps != NULL);
    f->times.analysis = t[1];
    f->times.numeric  = t[2];
  }
  PetscCall(CmsStagePop(timer));
  PetscFunctionReturn(0);
}

void CmsFactorTimesAdd(CmsFactorTimes *acc, const CmsFactorTimes *prev)
{
  acc->n += prev->n;
  acc->total += prev->total;
  acc->phases = (PetscBool)(acc->phases && prev->phases);
  acc->analysis += prev->analysis;
  acc->numeric += prev->numeric;
  acc->stats = (PetscBool)(acc->stats && prev->stats);
  acc->flops += prev->flops;
  acc->flops_busiest += prev->flops_busiest;
  acc->entries = PetscMax(acc->entries, prev->entries); /* the factors are never held at once */
}

PetscErrorCode CmsFactorMatSolve(CmsFactor *f, Mat B, Mat X, PetscInt block_size, const char what[])
{
  PetscInt N, nblocks;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(B, NULL, &N));
  if (block_size <= 0) block_size = N;
  nblocks = (N + block_size - 1) / PetscMax(block_size, 1);
  for (PetscInt k = 0; k < nblocks; k++) {
    PetscInt c0 = k * block_size, c1 = PetscMin(N, c0 + block_size);
    Mat      Bk, Xk;

    PetscCall(MatDenseGetSubMatrix(B, PETSC_DECIDE, PETSC_DECIDE, c0, c1, &Bk));
    PetscCall(MatDenseGetSubMatrix(X, PETSC_DECIDE, PETSC_DECIDE, c0, c1, &Xk));
    PetscCall(KSPMatSolve(f->ksp, Bk, Xk));
    PetscCall(MatDenseRestoreSubMatrix(X, &Xk));
    PetscCall(MatDenseRestoreSubMatrix(B, &Bk));
    if (nblocks > 1 && what) PetscCall(CmsProgress(PetscObjectComm((PetscObject)B), "%s: block %" PetscInt_FMT "/%" PetscInt_FMT " done (%" PetscInt_FMT " right-hand sides)", what, k + 1, nblocks, c1));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsFactorDestroy(CmsFactor *f)
{
  PetscFunctionBeginUser;
  PetscCall(KSPDestroy(&f->ksp));
  PetscCall(CmsMumpsDestroy(&f->mumps));
  PetscCall(MatDestroy(&f->A));
  PetscFunctionReturn(0);
}

/* The BLAS actually mapped into this process (Debian's alternatives decide it at run time). */
PetscErrorCode CmsBlasName(char name[], size_t len)
{
  FILE *fp = fopen("/proc/self/maps", "r");
  char  line[1024];

  PetscFunctionBeginUser;
  PetscCall(PetscStrncpy(name, "unknown", len));
  if (!fp) PetscFunctionReturn(0);
  while (fgets(line, sizeof(line), fp)) {
    char *p = strstr(line, "/");
    if (!p) continue;
    if (strstr(p, "openblas")) {
      PetscCall(PetscStrncpy(name, "OpenBLAS", len));
      break;
    }
    if (strstr(p, "libmkl")) {
      PetscCall(PetscStrncpy(name, "MKL", len));
      break;
    }
    if (strstr(p, "blis")) {
      PetscCall(PetscStrncpy(name, "BLIS", len));
      break;
    }
    if (strstr(p, "atlas")) {
      PetscCall(PetscStrncpy(name, "ATLAS", len));
      break;
    }
    if (strstr(p, "/blas/libblas.so")) PetscCall(PetscStrncpy(name, "reference BLAS (netlib)", len));
  }
  fclose(fp);
  PetscFunctionReturn(0);
}

/* C = A - sigma B, with what a factorization uses of A: the mesh's ordering anchors and
   Craig-Bampton's decoupled boundary rows (none for a matrix not decoupled). */
PetscErrorCode CmsMatShifted(Mat A, Mat B, PetscReal sigma, Mat *C)
{
  PetscFunctionBeginUser;
  PetscCall(MatDuplicate(A, MAT_COPY_VALUES, C));
  PetscCall(MatAXPY(*C, -sigma, B, SAME_NONZERO_PATTERN));
  PetscCall(CmsMatCopyOrderingAnchors(A, *C));
  PetscCall(CmsMatCopyDecoupledRows(A, *C));
  PetscFunctionReturn(0);
}

/* Sturm-sequence count: the number of eigenvalues of (A, B) below lambda is the number of
   negative pivots of the LDL^T factorization of A - lambda B (Sylvester's law of inertia).
   One symmetric-indefinite MUMPS factorization of that shifted matrix (prefix sturm_). */
PetscErrorCode CmsSturmCount(Mat A, Mat B, PetscReal lambda, PetscInt *count)
{
  Mat       C;
  PetscInt  nneg, nzero;
  PetscBool direct;

  PetscFunctionBeginUser;
  PetscCall(CmsOrderingRegister());
  PetscCall(CmsMatShifted(A, B, lambda, &C)); /* K_d - lambda M_d: the boundary pivots are 1 */
  PetscCall(MatSetOption(C, MAT_SYMMETRIC, PETSC_TRUE));
  PetscCall(MatSetOption(C, MAT_SPD, PETSC_FALSE));
  PetscCall(MumpsInertiaDefaults("sturm_"));
  PetscCall(MumpsDirect(&direct));
  if (direct) { /* the interface of the shared factorization */
    CmsMumps mu;
    PetscCall(CmsMumpsCreate(C, "sturm_", PETSC_FALSE, &mu));
    PetscCall(CmsMumpsGetInertia(mu, &nneg, &nzero));
    PetscCall(CmsMumpsDestroy(&mu));
  } else {
    KSP      ksp;
    PC       pc;
    Mat      F;
    PetscInt npos;

    PetscCall(KSPCreate(PetscObjectComm((PetscObject)A), &ksp));
    PetscCall(KSPSetOptionsPrefix(ksp, "sturm_"));
    PetscCall(KSPSetOperators(ksp, C, C));
    PetscCall(KSPSetType(ksp, KSPPREONLY));
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PCSetType(pc, PCCHOLESKY));
    PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
    PetscCall(KSPSetFromOptions(ksp));
    PetscCall(KSPSetUp(ksp));
    PetscCall(PetscMumpsCheckOrdering(ksp, "sturm_"));
    PetscCall(PCFactorGetMatrix(pc, &F));
    PetscCall(MatGetInertia(F, &nneg, &nzero, &npos));
    PetscCall(KSPDestroy(&ksp));
  }
  PetscCall(MatDestroy(&C));
  PetscCheck(nzero == 0, PetscObjectComm((PetscObject)A), PETSC_ERR_USER_INPUT, "the frequency cutoff is an eigenvalue of the model (%" PetscInt_FMT " zero pivots): move -cms_fmax slightly", nzero);
  *count = nneg;
  PetscFunctionReturn(0);
}
