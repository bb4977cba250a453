/* The reduction object: method registry, options, and the pipeline shared by all methods
   (raw basis -> projection -> orthonormalization -> a posteriori check). */
#include "flexcms.h"

const char *const CmsRawKindNames[]  = {"constraint", "normal", "rigid", "attachment"};
const char *const CmsModeKindNames[] = {"rigid", "elastic", "boundary", "constraint", "normal"};

static PetscFunctionList CmsReductionList       = NULL;
static PetscBool         CmsReductionRegistered = PETSC_FALSE;

PetscErrorCode CmsReductionRegister(const char name[], PetscErrorCode (*create)(CmsReduction))
{
  PetscFunctionBeginUser;
  PetscCall(PetscFunctionListAdd(&CmsReductionList, name, create));
  PetscFunctionReturn(0);
}

static PetscErrorCode CmsReductionFinalizePackage(void)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFunctionListDestroy(&CmsReductionList));
  CmsReductionRegistered = PETSC_FALSE;
  PetscFunctionReturn(0);
}

/* Adding a method is adding a file and one line here. */
PetscErrorCode CmsReductionRegisterAll(void)
{
  PetscFunctionBeginUser;
  if (CmsReductionRegistered) PetscFunctionReturn(0);
  CmsReductionRegistered = PETSC_TRUE;
  PetscCall(PetscRegisterFinalize(CmsReductionFinalizePackage));
  PetscCall(CmsReductionRegister("cb", CmsReductionCreate_CB));
  PetscCall(CmsReductionRegister("modal", CmsReductionCreate_Modal));
  PetscCall(CmsReductionRegister("cc", CmsReductionCreate_CC));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionCreate(MPI_Comm comm, CmsReduction *red)
{
  CmsReduction r;

  PetscFunctionBeginUser;
  PetscCall(CmsReductionRegisterAll());
  PetscCall(PetscNew(&r));
  r->comm           = comm;
  r->nmodes         = 10;
  r->block_size     = 64;
  r->orthonormalize = PETSC_TRUE;
  r->rigid_tol      = 1e-5;
  r->dependent_tol  = 1e-10;
  r->ortho_cond     = 1e4;
  r->shift_rel      = 1e-8;
  r->max_rigid      = 6;
  r->rigid_check_tol = 1e-8;
  r->check          = PETSC_TRUE;
  r->shift          = 0;
  r->fmax           = 0;
  r->resid_tol      = 1e-3;
  r->allow_unconverged = PETSC_FALSE;
  r->sturm_count    = -1;
  PetscCall(PetscStrncpy(r->method, "cb", sizeof(r->method)));
  *red = r;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionSetOperators(CmsReduction red, Mat K, Mat M, IS is_b, Vec sign_w)
{
  PetscFunctionBeginUser;
  PetscCall(PetscObjectReference((PetscObject)K));
  PetscCall(PetscObjectReference((PetscObject)M));
  if (is_b) PetscCall(PetscObjectReference((PetscObject)is_b));
  if (sign_w) PetscCall(PetscObjectReference((PetscObject)sign_w));
  PetscCall(MatDestroy(&red->K));
  PetscCall(MatDestroy(&red->M));
  PetscCall(ISDestroy(&red->is_b));
  PetscCall(VecDestroy(&red->sign_w));
  red->K      = K;
  red->M      = M;
  red->is_b   = is_b;
  red->sign_w = sign_w;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionSetRigidBodyModes(CmsReduction red, Mat R)
{
  PetscFunctionBeginUser;
  if (R) PetscCall(PetscObjectReference((PetscObject)R));
  PetscCall(MatDestroy(&red->R));
  red->R = R;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionSetType(CmsReduction red, const char method[])
{
  PetscErrorCode (*create)(CmsReduction);

  PetscFunctionBeginUser;
  PetscCall(PetscFunctionListFind(CmsReductionList, method, &create));
  PetscCheck(create, red->comm, PETSC_ERR_USER_INPUT, "unknown -cms_method \"%s\" (available: cb, cc, modal)", method);
  PetscCall(PetscStrncpy(red->method, method, sizeof(red->method)));
  PetscCall((*create)(red));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionSetFromOptions(CmsReduction red)
{
  char method[64];

  PetscFunctionBeginUser;
  PetscCall(PetscStrncpy(method, red->method, sizeof(method)));
  PetscOptionsBegin(red->comm, NULL, "flexcms reduction", NULL);
  PetscCall(PetscOptionsFList("-cms_method", "Reduction method", "CmsReductionSetType", CmsReductionList, method, method, sizeof(method), NULL));
  PetscCall(PetscOptionsInt("-cms_nmodes", "Number of normal modes (fixed-boundary for cb; elastic free-interface for cc; of the model, rigid ones included, for modal)", NULL, red->nmodes, &red->nmodes, NULL));
  PetscCall(PetscOptionsInt("-cms_block_size", "Right-hand sides per block in the static (constraint-mode) solves", NULL, red->block_size, &red->block_size, NULL));
  PetscCall(PetscOptionsBool("-cms_orthonormalize", "Orthonormalize the raw CMS basis (dense eigensolve of the reduced model)", NULL, red->orthonormalize, &red->orthonormalize, NULL));
  PetscCall(PetscOptionsReal("-cms_rigid_tol", "A mode is rigid if its frequency is at most this times the highest frequency of the reduced model", NULL, red->rigid_tol, &red->rigid_tol, NULL));
  PetscCall(PetscOptionsInt("-cms_max_rigid", "Most zero-frequency modes accepted; more is a mechanism and an error", NULL, red->max_rigid, &red->max_rigid, NULL));
  PetscCall(PetscOptionsReal("-cms_dependent_tol", "Reduced-mass directions below this (relative, after diagonal scaling) are dependent and removed", NULL, red->dependent_tol, &red->dependent_tol, NULL));
  PetscCall(PetscOptionsReal("-cms_ortho_cond", "Orthonormalize in two passes on the full vectors (exact to round-off, O(n nr^2)) when the scaled reduced mass is worse conditioned than this", NULL, red->ortho_cond, &red->ortho_cond, NULL));
  PetscCall(PetscOptionsReal("-cms_shift_rel", "modal: shift sigma = -shift_rel * mean(diag K / diag M) of the factorization K - sigma M", NULL, red->shift_rel, &red->shift_rel, NULL));
  PetscCall(PetscOptionsReal("-cms_rigid_check_tol", "cc: a geometric rigid motion is accepted if ||K phi|| <= tol ||K|| ||phi||", NULL, red->rigid_check_tol, &red->rigid_check_tol, NULL));
  PetscCall(PetscOptionsReal("-cms_fmax", "Compute every normal mode below this frequency (Hz), counted by a Sturm sequence (one extra factorization); overrides -cms_nmodes", NULL, red->fmax, &red->fmax, NULL));
  PetscCall(PetscOptionsReal("-cms_residual_tol", "A normal mode whose relative eigensolver residual exceeds this fails the run (exit 3)", NULL, red->resid_tol, &red->resid_tol, NULL));
  PetscCall(PetscOptionsBool("-cms_allow_unconverged", "Only warn when normal modes fail -cms_residual_tol", NULL, red->allow_unconverged, &red->allow_unconverged, NULL));
  PetscCall(PetscOptionsBool("-cms_check", "A posteriori check: full-model residual of every final mode and orthogonality", NULL, red->check, &red->check, NULL));
  PetscOptionsEnd();
  PetscCheck(red->nmodes >= 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_nmodes %" PetscInt_FMT " must be non-negative", red->nmodes);
  PetscCheck(red->block_size > 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_block_size %" PetscInt_FMT " must be positive", red->block_size);
  PetscCheck(red->rigid_tol >= 0 && red->rigid_tol < 1, red->comm, PETSC_ERR_USER_INPUT, "-cms_rigid_tol %g must lie in [0, 1)", (double)red->rigid_tol);
  PetscCheck(red->fmax >= 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_fmax %g must be non-negative (Hz)", (double)red->fmax);
  PetscCheck(red->shift_rel > 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_shift_rel %g must be positive", (double)red->shift_rel);
  PetscCall(CmsReductionSetType(red, method));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionCompute(CmsReduction red, CmsTimer *timer)
{
  PetscFunctionBeginUser;
  PetscCheck(red->K && red->M, red->comm, PETSC_ERR_ORDER, "call CmsReductionSetOperators() first");
  PetscCheck(red->build, red->comm, PETSC_ERR_ORDER, "call CmsReductionSetType() first");
  PetscCall((*red->build)(red, timer));
  {
    PetscInt  nbad = 0, worst = -1;
    PetscReal rmax = 0;
    /* the eigensolver's residual is relative to |lambda|; for zero-frequency modes of a shifted
       problem it is taken relative to max(|lambda|, |sigma|) instead */
    for (PetscInt j = 0; j < red->nr; j++) {
      PetscReal l = PetscAbsReal(red->raw_lambda[j]), r = red->raw_resid[j] * l / PetscMax(l, PetscMax(PetscAbsReal(red->shift), PETSC_MIN_REAL));
      if (red->raw_kind[j] == CMS_RAW_NORMAL && r > red->resid_tol) {
        nbad++;
        if (r > rmax) {
          rmax  = r;
          worst = j;
        }
      }
    }
    if (nbad) {
      PetscCall(PetscFPrintf(red->comm, PETSC_STDERR, "flexcms: %s: %" PetscInt_FMT " normal mode(s) fail the residual tolerance %g (worst: raw mode %" PetscInt_FMT ", residual %g)\n", red->allow_unconverged ? "WARNING" : "error", nbad, (double)red->resid_tol, worst + 1, (double)rmax));
      PetscCheck(red->allow_unconverged, red->comm, PETSC_ERR_NOT_CONVERGED, "%" PetscInt_FMT " normal mode(s) not converged to -cms_residual_tol %g (tighten -fixed_eps_tol/-free_eps_tol, or accept with -cms_allow_unconverged)", nbad, (double)red->resid_tol);
    }
  }
  PetscCall(CmsStagePush(timer, CMS_STAGE_PROJECT));
  PetscCall(CmsReductionProject(red));
  PetscCall(CmsStagePop(timer));
  PetscCall(CmsStagePush(timer, CMS_STAGE_ORTHO));
  if (red->orthonormalize) PetscCall(CmsReductionOrthonormalize(red));
  else PetscCall(CmsReductionRawAsFinal(red));
  PetscCall(CmsStagePop(timer));
  PetscCall(CmsStagePush(timer, CMS_STAGE_CHECK));
  PetscCall(CmsReductionCheck(red));
  PetscCall(CmsStagePop(timer));
  PetscFunctionReturn(0);
}

/* -cms_fmax: the number of normal modes of (A, B) below (2 pi fmax)^2 by the Sturm count, less
   nexclude (rigid modes handled separately); *nmodes unchanged when -cms_fmax is not given. */
PetscErrorCode CmsReductionModesBelowFmax(CmsReduction red, Mat A, Mat B, PetscInt nexclude, PetscInt *nmodes)
{
  PetscInt count;

  PetscFunctionBeginUser;
  if (red->fmax <= 0) PetscFunctionReturn(0);
  PetscCall(CmsSturmCount(A, B, PetscSqr(2 * PETSC_PI * red->fmax), &count));
  red->sturm_count = count;
  *nmodes          = count - nexclude;
  PetscCall(CmsProgress(red->comm, "Sturm count: %" PetscInt_FMT " eigenvalues below %g Hz", count, (double)red->fmax));
  PetscCheck(*nmodes > 0, red->comm, PETSC_ERR_USER_INPUT, "no normal mode below -cms_fmax %g Hz (Sturm count %" PetscInt_FMT ")", (double)red->fmax, count);
  red->nmodes = *nmodes;
  PetscFunctionReturn(0);
}

/* Every computed mode lies below the cutoff (the count says that none is missing). */
PetscErrorCode CmsReductionCheckFmax(CmsReduction red, const CmsEigenResult *eig)
{
  PetscReal lf = PetscSqr(2 * PETSC_PI * red->fmax);

  PetscFunctionBeginUser;
  if (red->fmax <= 0 || !eig->nconv) PetscFunctionReturn(0);
  PetscCheck(eig->lambda[eig->nconv - 1] <= lf * (1 + 1e-8), red->comm, PETSC_ERR_NOT_CONVERGED, "-cms_fmax %g Hz: the eigensolver's %" PetscInt_FMT "-th mode (%g Hz) lies above the cutoff although the Sturm count found %" PetscInt_FMT " modes below it", (double)red->fmax, eig->nconv, (double)(PetscSqrtReal(PetscMax(eig->lambda[eig->nconv - 1], 0)) / (2 * PETSC_PI)), red->sturm_count);
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionDestroy(CmsReduction *red)
{
  CmsReduction r = *red;

  PetscFunctionBeginUser;
  if (!r) PetscFunctionReturn(0);
  PetscCall(MatDestroy(&r->K));
  PetscCall(MatDestroy(&r->M));
  PetscCall(ISDestroy(&r->is_b));
  PetscCall(VecDestroy(&r->sign_w));
  PetscCall(MatDestroy(&r->R));
  PetscCall(MatDestroy(&r->T));
  PetscCall(MatDestroy(&r->Phi));
  PetscCall(PetscFree3(r->raw_kind, r->raw_lambda, r->raw_resid));
  PetscCall(PetscFree2(r->Khat, r->Mhat));
  PetscCall(PetscFree(r->Q));
  PetscCall(PetscFree4(r->lambda, r->gen_mass, r->gen_stiff, r->residual));
  PetscCall(PetscFree2(r->kind, r->enabled));
  PetscCall(PetscFree(r));
  *red = NULL;
  PetscFunctionReturn(0);
}
