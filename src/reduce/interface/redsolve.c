/* The pipeline shared by the methods: raw basis -> projection -> orthonormalization -> mode
   selection -> check. */
#include "flexcms/private/reduceimpl.h"

/* An eigenvalue below this many times u lambda_max is at the rounding level of K. */
#define CMS_RESOLVED_FLOOR 1e2

PetscErrorCode CmsReductionSetUp(CmsReduction red)
{
  PetscFunctionBeginUser;
  if (red->setupcalled) PetscFunctionReturn(0);
  PetscCheck(red->K && red->M, PetscObjectComm((PetscObject)red), PETSC_ERR_ORDER, "call CmsReductionSetOperators() first");
  if (!((PetscObject)red)->type_name) PetscCall(CmsReductionSetType(red, CMSREDUCTIONCB));
  if ((red->factors && !red->factor) || (red->eig_prefix && !red->eps && (red->nmodes > 0 || red->fmax > 0))) PetscCall(CmsReductionCreateSolvers(red));
  if (red->ops->setup) PetscCall((*red->ops->setup)(red));
  red->setupcalled = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* The eigensolver's residuals of the raw normal modes against -cms_residual_tol: relative to
   |lambda|, for zero-frequency modes of a shifted problem relative to max(|lambda|, |sigma|). A
   relative residual of order 1 or more is no convergence problem: the factorization is not an
   inverse, i.e. the factored matrix is (numerically) singular. */
PetscErrorCode CmsReductionCheckResiduals(CmsReduction red, const char hint[])
{
  MPI_Comm  comm = PetscObjectComm((PetscObject)red);
  PetscInt  nbad = 0, worst = -1;
  PetscReal rmax = 0;

  PetscFunctionBeginUser;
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
  if (!nbad) PetscFunctionReturn(0);
  {
    char      why[640] = "";
    PetscReal dmax, floor;
    /* the rounding of K limits what any eigenvalue can be resolved to: about u lambda_max, and
       lambda_max >= max_j K_jj / M_jj (the Rayleigh quotient of a unit vector) */
    PetscCall(CmsReductionDiagonalRatioMax(red, &dmax));
    floor = CMS_RESOLVED_FLOOR * PETSC_MACHINE_EPSILON * dmax;
    if (PetscAbsReal(red->raw_lambda[worst]) <= floor)
      PetscCall(PetscSNPrintf(why, sizeof(why), "; the factored matrix is numerically singular: the mode's eigenvalue %g (rad/s)^2 lies below %g, %d times the rounding error u lambda_max of K (lambda_max >= max K_jj/M_jj = %g), which double precision cannot resolve: a part so thin or slender, or of so high a stiffness contrast, that its lowest modes are lost to rounding, or a mechanism (docs/user/limitations.md)", (double)red->raw_lambda[worst], (double)floor, (int)CMS_RESOLVED_FLOOR, (double)dmax));
    else if (rmax >= 1) PetscCall(PetscStrncpy(why, "; a residual above 1 means the factored matrix is singular: a mechanism (parts joined at a point or a line), or a part not held by its supports and interfaces", sizeof(why)));
    PetscCall(PetscFPrintf(comm, PETSC_STDERR, "flexcms: %s: %" PetscInt_FMT " normal mode(s) fail the residual tolerance %g (worst: raw mode %" PetscInt_FMT ", residual %g)%s\n", red->allow_unconverged ? "WARNING" : "error", nbad, (double)red->resid_tol, worst + 1, (double)rmax, why));
    PetscCheck(red->allow_unconverged, comm, PETSC_ERR_NOT_CONVERGED, "%" PetscInt_FMT " normal mode(s) not converged to -cms_residual_tol %g (%s)", nbad, (double)red->resid_tol, rmax >= 1 || PetscAbsReal(red->raw_lambda[worst]) <= floor ? "singular model: see above" : hint);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionCompute(CmsReduction red)
{
  char hint[256];

  PetscFunctionBeginUser;
  PetscCall(CmsReductionSetUp(red));
  PetscCall((*red->ops->computebasis)(red));
  if (red->eig_prefix) PetscCall(PetscSNPrintf(hint, sizeof(hint), "tighten -%seps_tol, or accept with -cms_allow_unconverged", red->eig_prefix));
  else PetscCall(PetscStrncpy(hint, "accept with -cms_allow_unconverged", sizeof(hint)));
  PetscCall(CmsReductionCheckResiduals(red, hint));
  PetscCall(CmsLogStagePush(CMS_STAGE_PROJECT));
  PetscCall(CmsReductionProject(red));
  PetscCall(CmsLogStagePop());
  /* stages that are not asked for are not entered (the summary and the file show them skipped) */
  if (red->orthonormalize) {
    PetscCall(CmsLogStagePush(CMS_STAGE_ORTHO));
    PetscCall(CmsReductionOrthonormalize(red));
    PetscCall(CmsLogStagePop());
  } else PetscCall(CmsReductionRawAsFinal(red));
  PetscCall(CmsReductionSelectModes(red));
  if (red->check) {
    PetscCall(CmsLogStagePush(CMS_STAGE_CHECK));
    PetscCall(CmsReductionCheck(red));
    PetscCall(CmsLogStagePop());
  } else PetscCall(CmsReductionCheck(red)); /* the orthogonality from the reduced matrices only */
  PetscCall(PetscObjectViewFromOptions((PetscObject)red, NULL, "-view"));
  PetscFunctionReturn(0);
}
