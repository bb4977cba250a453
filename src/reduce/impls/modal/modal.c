/* Standard modal reduction: the lowest normal modes of the free or supported model
   (docs/theory/modal.md). A free part has zero-frequency modes and a singular K, so the
   factorization is of K - sigma M with a small negative shift sigma (never of K itself). The
   rigid-body modes are not searched by the eigensolver: they are the geometric motions that K
   annihilates (exact, and independent of the partition), deflated from the shifted eigenproblem,
   which then finds the elastic modes only. Zero modes beyond them (declared mechanisms) are still
   found by the eigensolver. */
#include "flexcms/private/reduceimpl.h"

typedef struct {
  PetscReal shift_rel;       /* sigma = -shift_rel * mean(diag K / diag M) */
  PetscReal rigid_check_tol; /* a geometric motion is rigid if ||K phi|| <= tol ||K|| ||phi|| */
} CmsReduction_Modal;

static PetscErrorCode CmsReductionSetFromOptions_Modal(CmsReduction red, PetscOptionItems *PetscOptionsObject)
{
  CmsReduction_Modal *ctx  = (CmsReduction_Modal *)red->data;
  MPI_Comm            comm = PetscObjectComm((PetscObject)red);

  PetscFunctionBeginUser;
  PetscOptionsHeadBegin(PetscOptionsObject, "Standard modal reduction (-cms_method modal)");
  PetscCall(PetscOptionsReal("-modal_shift_rel", "Shift sigma = -shift_rel * mean(diag K / diag M) of the factorization K - sigma M", NULL, ctx->shift_rel, &ctx->shift_rel, NULL));
  PetscCall(PetscOptionsReal("-modal_rigid_check_tol", "A geometric rigid motion is a rigid-body mode if ||K phi|| <= tol ||K|| ||phi||", NULL, ctx->rigid_check_tol, &ctx->rigid_check_tol, NULL));
  PetscOptionsHeadEnd();
  PetscCheck(ctx->shift_rel > 0, comm, PETSC_ERR_USER_INPUT, "-cms_modal_shift_rel %g must be positive", (double)ctx->shift_rel);
  PetscCheck(ctx->rigid_check_tol > 0 && ctx->rigid_check_tol < 1, comm, PETSC_ERR_USER_INPUT, "-cms_modal_rigid_check_tol %g must lie in (0, 1)", (double)ctx->rigid_check_tol);
  PetscFunctionReturn(0);
}

/* T = [Phi_r | Phi_e]: the rigid modes, then the elastic ones. */
static PetscErrorCode AssembleBasis(CmsReduction red, Mat Phir, PetscInt nrig, Mat Ve, PetscInt neig)
{
  PetscInt n, N, nm = nrig + neig;
  Mat      dst, src;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(red->K, &N, NULL));
  PetscCall(MatGetLocalSize(red->K, &n, NULL));
  PetscCall(MatDestroy(&red->T));
  PetscCall(MatCreateDense(PetscObjectComm((PetscObject)red), n, PETSC_DECIDE, N, nm, NULL, &red->T));
  if (nrig) {
    PetscCall(MatDenseGetSubMatrix(Phir, PETSC_DECIDE, PETSC_DECIDE, 0, nrig, &src));
    PetscCall(MatDenseGetSubMatrix(red->T, PETSC_DECIDE, PETSC_DECIDE, 0, nrig, &dst));
    PetscCall(MatCopy(src, dst, SAME_NONZERO_PATTERN));
    PetscCall(MatDenseRestoreSubMatrix(red->T, &dst));
    PetscCall(MatDenseRestoreSubMatrix(Phir, &src));
  }
  if (neig) {
    PetscCall(MatDenseGetSubMatrix(red->T, PETSC_DECIDE, PETSC_DECIDE, nrig, nm, &dst));
    PetscCall(MatCopy(Ve, dst, SAME_NONZERO_PATTERN));
    PetscCall(MatDenseRestoreSubMatrix(red->T, &dst));
  }
  PetscCall(PetscObjectSetName((PetscObject)red->T, "cms_basis"));
  PetscFunctionReturn(0);
}

static PetscErrorCode CmsReductionComputeBasis_Modal(CmsReduction red)
{
  CmsReduction_Modal *ctx  = (CmsReduction_Modal *)red->data;
  MPI_Comm            comm = PetscObjectComm((PetscObject)red);
  Mat                 A, Phir = NULL, D = NULL;
  CmsEigenResult      eig;
  PetscInt            N, nm = red->nmodes, nrig = 0, neig;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(red->K, &N, NULL));
  PetscCall(CmsReductionModesBelowFmax(red, red->K, red->M, 0, &nm));
  PetscCheck(nm > 0, comm, PETSC_ERR_USER_INPUT, "-cms_method modal needs -cms_nmodes > 0");
  if (!(nm < N)) {
    char src[128];
    PetscCall(CmsReductionModesSource(red, src, sizeof(src)));
    SETERRQ(comm, PETSC_ERR_USER_INPUT, "%s: %" PetscInt_FMT " modes must be fewer than the %" PetscInt_FMT " free DOF", src, nm, N);
  }
  PetscCall(CmsReductionAutoShift(red, ctx->shift_rel, &red->shift));
  PetscCall(CmsReductionFactorAt(red, red->shift, &A));

  PetscCall(CmsLogStagePush(CMS_STAGE_EIGEN));
  PetscCall(CmsReductionRigidModes(red, ctx->rigid_check_tol, &Phir, &nrig));
  nrig = PetscMin(nrig, nm);
  neig = nm - nrig;
  PetscCall(PetscMemzero(&eig, sizeof(eig)));
  if (neig) {
    if (nrig) PetscCall(MatDenseGetSubMatrix(Phir, PETSC_DECIDE, PETSC_DECIDE, 0, nrig, &D));
    PetscCall(CmsEigenSetProblem(red->eps, red->factor, red->M, red->shift, neig, D));
    if (nrig) PetscCall(MatDenseRestoreSubMatrix(Phir, &D));
    PetscCall(CmsEigenSolve(red->eps, &eig));
    PetscCall(CmsReductionCheckFmax(red, &eig));
    PetscCall(CmsDenseFixSigns(eig.V, red->sign_w, NULL));
  }
  PetscCall(CmsReductionReleaseSolvers(red));
  PetscCall(CmsLogStagePop());

  PetscCall(CmsReductionRecordRaw(red, 0, nm, nrig, neig ? &eig : NULL));
  for (PetscInt j = 0; j < nrig; j++) red->raw_kind[j] = CMS_RAW_RIGID; /* lambda 0, residual 0 */
  PetscCall(AssembleBasis(red, Phir, nrig, eig.V, neig));
  if (!neig) red->eig_its = 0;
  PetscCall(MatDestroy(&Phir));
  PetscCall(CmsEigenResultDestroy(&eig));
  PetscCall(MatDestroy(&A));
  PetscFunctionReturn(0);
}

static PetscErrorCode CmsReductionDestroy_Modal(CmsReduction red)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(red->data));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionCreate_Modal(CmsReduction red)
{
  CmsReduction_Modal *ctx;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&ctx));
  ctx->shift_rel         = 1e-8;
  ctx->rigid_check_tol   = 1e-8;
  red->data              = ctx;
  red->ops->setfromoptions = CmsReductionSetFromOptions_Modal;
  red->ops->computebasis = CmsReductionComputeBasis_Modal;
  red->ops->destroy      = CmsReductionDestroy_Modal;
  red->factors           = PETSC_TRUE;
  red->eig_prefix        = "free_";
  PetscFunctionReturn(0);
}
