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
  PetscCall(PetscOptionsBool("-cms_check", "A posteriori check: full-model residual of every final mode and orthogonality", NULL, red->check, &red->check, NULL));
  PetscOptionsEnd();
  PetscCheck(red->nmodes >= 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_nmodes %" PetscInt_FMT " must be non-negative", red->nmodes);
  PetscCheck(red->block_size > 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_block_size %" PetscInt_FMT " must be positive", red->block_size);
  PetscCheck(red->rigid_tol >= 0 && red->rigid_tol < 1, red->comm, PETSC_ERR_USER_INPUT, "-cms_rigid_tol %g must lie in [0, 1)", (double)red->rigid_tol);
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
