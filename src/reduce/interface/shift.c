/* The factorizations of a reduction: of K (Craig-Bampton's interior), of K - sigma M with the
   automatic shift (free and shifted problems), and the Sturm count of -cms_fmax. */
#include "flexcms/private/reduceimpl.h"

/* The diagonals of K and M of the reduction's operators, this rank's part: dk, dm and their arrays
   k, m of n entries (DiagonalsRestore releases them). */
static PetscErrorCode DiagonalsGet(CmsReduction red, Vec *dk, Vec *dm, const PetscScalar **k, const PetscScalar **m, PetscInt *n)
{
  PetscFunctionBeginUser;
  PetscCall(MatCreateVecs(red->K, dk, NULL));
  PetscCall(VecDuplicate(*dk, dm));
  PetscCall(MatGetDiagonal(red->K, *dk));
  PetscCall(MatGetDiagonal(red->M, *dm));
  PetscCall(VecGetLocalSize(*dk, n));
  PetscCall(VecGetArrayRead(*dk, k));
  PetscCall(VecGetArrayRead(*dm, m));
  PetscFunctionReturn(0);
}

static PetscErrorCode DiagonalsRestore(Vec *dk, Vec *dm, const PetscScalar **k, const PetscScalar **m)
{
  PetscFunctionBeginUser;
  PetscCall(VecRestoreArrayRead(*dk, k));
  PetscCall(VecRestoreArrayRead(*dm, m));
  PetscCall(VecDestroy(dk));
  PetscCall(VecDestroy(dm));
  PetscFunctionReturn(0);
}

/* sigma = -shift_rel * mean_j(K_jj / M_jj): the mean diagonal ratio is of the order of the
   highest eigenvalue of the mesh, so the shifted matrix is safely positive definite while the
   shift stays far below the elastic eigenvalues of interest. */
PetscErrorCode CmsReductionAutoShift(CmsReduction red, PetscReal shift_rel, PetscReal *sigma)
{
  Vec                dk, dm;
  const PetscScalar *k, *m;
  PetscInt           n, N;
  PetscReal          s = 0;
  PetscInt           nm = 0;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(red->K, &N, NULL));
  PetscCall(DiagonalsGet(red, &dk, &dm, &k, &m, &n));
  for (PetscInt i = 0; i < n; i++) {
    PetscCheck(PetscRealPart(m[i]) >= 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "mass matrix has a negative diagonal entry at equation %" PetscInt_FMT, i);
    if (PetscRealPart(m[i]) == 0) continue; /* massless: RBE3 multipliers and reference nodes */
    s += PetscRealPart(k[i]) / PetscRealPart(m[i]);
    nm++;
  }
  PetscCall(DiagonalsRestore(&dk, &dm, &k, &m));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &s, 1, MPIU_REAL, MPIU_SUM, PetscObjectComm((PetscObject)red)));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &nm, 1, MPIU_INT, MPI_SUM, PetscObjectComm((PetscObject)red)));
  PetscCheck(nm > 0, PetscObjectComm((PetscObject)red), PETSC_ERR_USER_INPUT, "the mass matrix has no positive diagonal entry (of %" PetscInt_FMT " equations)", N);
  *sigma = -shift_rel * s / nm;
  PetscFunctionReturn(0);
}

/* max_j K_jj / M_jj over the equations with mass: a lower bound of the largest eigenvalue of
   (K, M), the scale of the rounding error of K in eigenvalue terms. */
PetscErrorCode CmsReductionDiagonalRatioMax(CmsReduction red, PetscReal *dmax)
{
  Vec                dk, dm;
  const PetscScalar *k, *m;
  PetscInt           n;

  PetscFunctionBeginUser;
  *dmax = 0;
  PetscCall(DiagonalsGet(red, &dk, &dm, &k, &m, &n));
  for (PetscInt i = 0; i < n; i++)
    if (PetscRealPart(m[i]) > 0) *dmax = PetscMax(*dmax, PetscRealPart(k[i]) / PetscRealPart(m[i]));
  PetscCall(DiagonalsRestore(&dk, &dm, &k, &m));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, dmax, 1, MPIU_REAL, MPIU_MAX, PetscObjectComm((PetscObject)red)));
  PetscFunctionReturn(0);
}

/* The one factorization of A (stage "factor") and its times recorded. */
PetscErrorCode CmsReductionFactor(CmsReduction red, Mat A, const char what[])
{
  CmsFactorTimes t;
  PetscInt       N;

  PetscFunctionBeginUser;
  PetscCall(CmsLogStagePush(CMS_STAGE_FACTOR));
  PetscCall(CmsFactorSetOperator(red->factor, A, red->nlag, PETSC_FALSE));
  PetscCall(CmsFactorSetUp(red->factor));
  PetscCall(CmsLogStagePop());
  PetscCall(CmsFactorGetTimes(red->factor, &t));
  red->factor_times = t;
  PetscCall(MatGetSize(A, &N, NULL));
  PetscCall(CmsProgress(PetscObjectComm((PetscObject)red), "factorization of %s (%" PetscInt_FMT " DOF): %.2f s", what, N, t.total));
  PetscFunctionReturn(0);
}

/* A = K - sigma M and its factorization. */
PetscErrorCode CmsReductionFactorAt(CmsReduction red, PetscReal sigma, Mat *A)
{
  char what[64];

  PetscFunctionBeginUser;
  PetscCall(CmsMatShifted(red->K, red->M, sigma, A));
  PetscCall(PetscSNPrintf(what, sizeof(what), "K - sigma M (sigma = %g)", (double)sigma));
  PetscCall(CmsReductionFactor(red, *A, what));
  PetscFunctionReturn(0);
}

/* Equations of B with a zero diagonal entry. B is positive semi-definite, so such a row is zero
   (|B_ij| <= sqrt(B_ii B_jj)) and each is an infinite eigenvalue of (A, B): massless DOF, RBE3
   multipliers, the boundary rows Craig-Bampton decouples. */
static PetscErrorCode ZeroDiagonalRows(Mat B, PetscInt *nzero)
{
  Vec                d;
  const PetscScalar *v;
  PetscInt           n;

  PetscFunctionBeginUser;
  *nzero = 0;
  PetscCall(MatCreateVecs(B, &d, NULL));
  PetscCall(MatGetDiagonal(B, d));
  PetscCall(VecGetLocalSize(d, &n));
  PetscCall(VecGetArrayRead(d, &v));
  for (PetscInt i = 0; i < n; i++) *nzero += PetscRealPart(v[i]) == 0;
  PetscCall(VecRestoreArrayRead(d, &v));
  PetscCall(VecDestroy(&d));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, nzero, 1, MPIU_INT, MPI_SUM, PetscObjectComm((PetscObject)B)));
  PetscFunctionReturn(0);
}

/* -cms_fmax: the number of normal modes of (A, B) below (2 pi fmax)^2 by the Sturm count, less
   nexclude (rigid modes handled separately); *nmodes unchanged when -cms_fmax is not given. A
   cutoff above every finite eigenvalue (the count reaches N - zero rows of B - multipliers, the
   dimension of the problem) asks for the whole spectrum: an input error naming -cms_fmax. */
PetscErrorCode CmsReductionModesBelowFmax(CmsReduction red, Mat A, Mat B, PetscInt nexclude, PetscInt *nmodes)
{
  MPI_Comm  comm = PetscObjectComm((PetscObject)red);
  PetscInt  count, N, nzero, nfinite;
  PetscBool fixed;

  PetscFunctionBeginUser;
  if (red->fmax <= 0) PetscFunctionReturn(0);
  PetscCall(CmsSturmCount(red->sturm, A, B, PetscSqr(2 * PETSC_PI * red->fmax), &count));
  count -= red->nlag; /* each RBE3 multiplier adds one negative pivot (A - lambda B is a saddle point) */
  red->sturm_count = count;
  *nmodes          = count - nexclude;
  PetscCall(CmsProgress(comm, "Sturm count: %" PetscInt_FMT " eigenvalues below %g Hz", count, (double)red->fmax));
  PetscCheck(*nmodes > 0, comm, PETSC_ERR_USER_INPUT, "no normal mode below -cms_fmax %g Hz (Sturm count %" PetscInt_FMT ")", (double)red->fmax, count);
  PetscCall(MatGetSize(A, &N, NULL));
  PetscCall(ZeroDiagonalRows(B, &nzero));
  nfinite = N - nzero - red->nlag; /* each multiplier also removes one DOF of motion */
  PetscCall(PetscStrcmp(red->eig_prefix, "fixed_", &fixed));
  PetscCheck(count < nfinite, comm, PETSC_ERR_USER_INPUT, "-cms_fmax %g Hz lies above every eigenvalue of the %s: the Sturm count finds %" PetscInt_FMT " below it, as many as the problem has (%" PetscInt_FMT "); the mesh resolves no frequency that high, and a reduced model keeps the modes well below the highest: lower -cms_fmax", (double)red->fmax, fixed ? "fixed-interface problem" : "model", count, nfinite);
  red->nmodes = *nmodes;
  PetscFunctionReturn(0);
}

/* The option that set the number of normal modes, for a message: "-cms_nmodes 20", or
   "-cms_fmax 1e+06 Hz (Sturm count 2394)". */
PetscErrorCode CmsReductionModesSource(CmsReduction red, char buf[], size_t len)
{
  PetscFunctionBeginUser;
  if (red->fmax > 0) PetscCall(PetscSNPrintf(buf, len, "-cms_fmax %g Hz (%" PetscInt_FMT " eigenvalues below it by the Sturm count)", (double)red->fmax, red->sturm_count));
  else PetscCall(PetscSNPrintf(buf, len, "-cms_nmodes %" PetscInt_FMT, red->nmodes));
  PetscFunctionReturn(0);
}

/* Every computed mode lies below the cutoff (the count says that none is missing). */
PetscErrorCode CmsReductionCheckFmax(CmsReduction red, const CmsEigenResult *eig)
{
  PetscReal lf = PetscSqr(2 * PETSC_PI * red->fmax);

  PetscFunctionBeginUser;
  if (red->fmax <= 0 || !eig->nconv) PetscFunctionReturn(0);
  PetscCheck(eig->lambda[eig->nconv - 1] <= lf * (1 + 1e-8), PetscObjectComm((PetscObject)red), PETSC_ERR_NOT_CONVERGED, "-cms_fmax %g Hz: the eigensolver's %" PetscInt_FMT "-th mode (%g Hz) lies above the cutoff although the Sturm count found %" PetscInt_FMT " modes below it", (double)red->fmax, eig->nconv, (double)(PetscSqrtReal(PetscMax(eig->lambda[eig->nconv - 1], 0)) / (2 * PETSC_PI)), red->sturm_count);
  PetscFunctionReturn(0);
}

