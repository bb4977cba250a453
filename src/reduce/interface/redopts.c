/* The options of the reduction (prefix cms_), of its method and of the solver objects it owns. */
#include "flexcms/private/reduceimpl.h"

/* Ranges of the common options. */
static PetscErrorCode CheckOptions(CmsReduction red)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)red);

  PetscFunctionBeginUser;
  {
    const PetscReal v[]  = {red->rigid_tol, red->dependent_tol, red->resid_tol, red->fmax, red->fmin, red->ortho_cond};
    const char     *n[] = {"-cms_rigid_tol", "-cms_dependent_tol", "-cms_residual_tol", "-cms_fmax", "-cms_fmin", "-cms_ortho_cond"};
    for (size_t k = 0; k < PETSC_STATIC_ARRAY_LENGTH(v); k++) PetscCheck(!PetscIsInfOrNanReal(v[k]), comm, PETSC_ERR_USER_INPUT, "%s %s: not a finite number", n[k], PetscIsNanReal(v[k]) ? "nan" : (v[k] > 0 ? "inf" : "-inf"));
  }
  PetscCheck(red->nmodes >= 0, comm, PETSC_ERR_USER_INPUT, "-cms_nmodes %" PetscInt_FMT " must be non-negative", red->nmodes);
  PetscCheck(red->block_size > 0, comm, PETSC_ERR_USER_INPUT, "-cms_block_size %" PetscInt_FMT " must be positive", red->block_size);
  PetscCheck(red->rigid_tol >= 0 && red->rigid_tol < 1, comm, PETSC_ERR_USER_INPUT, "-cms_rigid_tol %g must lie in [0, 1)", (double)red->rigid_tol);
  PetscCheck(red->max_rigid >= 0, comm, PETSC_ERR_USER_INPUT, "-cms_max_rigid %" PetscInt_FMT " must be non-negative (a free part has 6 rigid modes)", red->max_rigid);
  PetscCheck(red->dependent_tol >= 0 && red->dependent_tol < 1, comm, PETSC_ERR_USER_INPUT, "-cms_dependent_tol %g must lie in [0, 1)", (double)red->dependent_tol);
  PetscCheck(red->resid_tol > 0, comm, PETSC_ERR_USER_INPUT, "-cms_residual_tol %g must be positive", (double)red->resid_tol);
  PetscCheck(red->fmax >= 0, comm, PETSC_ERR_USER_INPUT, "-cms_fmax %g must be non-negative (Hz)", (double)red->fmax);
  /* the Sturm count factors K - (2 pi fmax)^2 M: its shift must be a finite number */
  PetscCheck(red->fmax < PetscSqrtReal(PETSC_MAX_REAL) / (4 * PETSC_PI) * 1e-3, comm, PETSC_ERR_USER_INPUT, "-cms_fmax %g Hz: too large, (2 pi fmax)^2 times the mass matrix overflows; no mesh has a mode that high: lower -cms_fmax", (double)red->fmax);
  PetscCheck(red->fmin >= 0, comm, PETSC_ERR_USER_INPUT, "-cms_fmin %g must be non-negative (Hz)", (double)red->fmin);
  PetscCheck(!(red->fmax > 0 && red->fmin >= red->fmax), comm, PETSC_ERR_USER_INPUT, "-cms_fmin %g must be below -cms_fmax %g (Hz)", (double)red->fmin, (double)red->fmax);
  PetscFunctionReturn(0);
}

/* The factorizations (every factoring method: prefix factor_; -cms_fmax one more for the Sturm
   count: sturm_) and the eigensolver, with their options read now, not after the factorization
   (minutes on a large model); without normal modes the eigensolver's options stay unread, so a
   stray one is reported as unused. */
PetscErrorCode CmsReductionCreateSolvers(CmsReduction red)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)red);

  PetscFunctionBeginUser;
  PetscCall(CmsFactorDestroy(&red->factor));
  PetscCall(CmsFactorDestroy(&red->sturm));
  PetscCall(EPSDestroy(&red->eps));
  if (red->factors) {
    PetscCall(CmsFactorCreate(comm, &red->factor));
    PetscCall(CmsFactorSetOptionsPrefix(red->factor, "factor_"));
    PetscCall(CmsFactorSetFromOptions(red->factor));
  }
  if (red->factors && red->fmax > 0) {
    PetscCall(CmsFactorCreate(comm, &red->sturm));
    PetscCall(CmsFactorSetOptionsPrefix(red->sturm, "sturm_"));
    PetscCall(CmsFactorSetFromOptions(red->sturm));
  }
  if (red->eig_prefix && (red->nmodes > 0 || red->fmax > 0)) PetscCall(CmsEigenCreate(comm, red->eig_prefix, &red->eps));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionReleaseSolvers(CmsReduction red)
{
  PetscFunctionBeginUser;
  PetscCall(EPSDestroy(&red->eps)); /* first: its ST holds the factor's KSP */
  if (red->factor) PetscCall(CmsFactorSetOperator(red->factor, NULL, 0, PETSC_FALSE));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionSetFromOptions(CmsReduction red)
{
  char      type[64];
  PetscBool has_en = PETSC_FALSE, has_dis = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(CmsReductionRegisterAll());
  PetscCall(PetscStrncpy(type, ((PetscObject)red)->type_name ? ((PetscObject)red)->type_name : CMSREDUCTIONCB, sizeof(type)));
  {
    const char *prefix;
    PetscCall(PetscObjectGetOptionsPrefix((PetscObject)red, &prefix));
    PetscCall(CmsOptionsCheckInt(PetscObjectComm((PetscObject)red), prefix, "nmodes", -PETSC_MAX_INT, PETSC_MAX_INT));
    PetscCall(CmsOptionsCheckInt(PetscObjectComm((PetscObject)red), prefix, "block_size", -PETSC_MAX_INT, PETSC_MAX_INT));
    PetscCall(CmsOptionsCheckInt(PetscObjectComm((PetscObject)red), prefix, "max_rigid", -PETSC_MAX_INT, PETSC_MAX_INT));
  }
  PetscObjectOptionsBegin((PetscObject)red);
  PetscCall(PetscOptionsFList("-method", "Reduction method", "CmsReductionSetType", CmsReductionList, type, type, sizeof(type), NULL));
  PetscCall(PetscOptionsInt("-nmodes", "Number of normal modes (fixed-boundary for cb; elastic free-interface for cc; of the model, rigid ones included, for modal)", "CmsReductionSetNumberModes", red->nmodes, &red->nmodes, NULL));
  PetscCall(PetscOptionsInt("-block_size", "Right-hand sides per block in the static (constraint- and attachment-mode) solves", NULL, red->block_size, &red->block_size, NULL));
  PetscCall(PetscOptionsBool("-orthonormalize", "Orthonormalize the raw CMS basis (dense eigensolve of the reduced model)", "CmsReductionSetOrthonormalize", red->orthonormalize, &red->orthonormalize, NULL));
  PetscCall(PetscOptionsReal("-rigid_tol", "A mode is rigid if its frequency is at most this times the highest frequency of the retained normal modes (or below the round-off floor 100 u lambda_max of the reduced model)", NULL, red->rigid_tol, &red->rigid_tol, NULL));
  PetscCall(PetscOptionsInt("-max_rigid", "Most zero-frequency modes accepted; more is a mechanism and an error", "CmsReductionSetMaxRigid", red->max_rigid, &red->max_rigid, NULL));
  PetscCall(PetscOptionsReal("-dependent_tol", "Reduced-mass directions below this (relative, after diagonal scaling) are dependent and removed", NULL, red->dependent_tol, &red->dependent_tol, &red->dependent_tol_set));
  PetscCall(PetscOptionsReal("-ortho_cond", "Orthonormalize in two passes on the full vectors (exact to round-off, O(n nr^2)) when the scaled reduced mass is worse conditioned than this", NULL, red->ortho_cond, &red->ortho_cond, NULL));
  PetscCall(PetscOptionsReal("-fmax", "Compute every normal mode below this frequency (Hz), counted by a Sturm sequence (one extra factorization); overrides -cms_nmodes", NULL, red->fmax, &red->fmax, NULL));
  PetscCall(PetscOptionsReal("-residual_tol", "A normal mode whose relative eigensolver residual exceeds this fails the run (exit 3)", NULL, red->resid_tol, &red->resid_tol, NULL));
  PetscCall(PetscOptionsBool("-allow_unconverged", "Only warn when normal modes fail -cms_residual_tol", NULL, red->allow_unconverged, &red->allow_unconverged, NULL));
  PetscCall(PetscOptionsBool("-check", "A posteriori check on the full model (K Phi, M Phi): residual of every final mode and orthogonality (off: /modes/residual -1)", NULL, red->check, &red->check, NULL));
  PetscCall(PetscOptionsReal("-fmin", "Final modes below this frequency (Hz) are disabled in /modes/enabled (with -cms_fmax: the band [fmin, fmax])", NULL, red->fmin, &red->fmin, NULL));
  PetscCall(PetscOptionsString("-enable", "Final modes enabled explicitly, 1-based as in the summary, e.g. 1-6,9 (wins over rigid and band)", NULL, red->enable_list, red->enable_list, sizeof(red->enable_list), &has_en));
  PetscCall(PetscOptionsString("-disable", "Final modes disabled explicitly, 1-based, e.g. 9,13-15", NULL, red->disable_list, red->disable_list, sizeof(red->disable_list), &has_dis));
  PetscCall(CmsReductionSetType(red, type));
  if (red->ops->setfromoptions) PetscCall((*red->ops->setfromoptions)(red, PetscOptionsObject));
  PetscOptionsEnd();
  PetscCall(CheckOptions(red));
  /* the syntax of the lists now, their range once the number of final modes is known */
  PetscCheck(!has_en || red->enable_list[0], PetscObjectComm((PetscObject)red), PETSC_ERR_USER_INPUT, "-cms_enable needs a list of mode numbers, e.g. 7,8,10-12");
  PetscCheck(!has_dis || red->disable_list[0], PetscObjectComm((PetscObject)red), PETSC_ERR_USER_INPUT, "-cms_disable needs a list of mode numbers, e.g. 9,13");
  PetscCall(CmsReductionCheckModeLists(red));
  PetscCall(CmsReductionCreateSolvers(red));
  PetscFunctionReturn(0);
}
