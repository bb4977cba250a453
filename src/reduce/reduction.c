/* The reduction object: method registry, options, and the pipeline shared by all methods
   (raw basis -> projection -> orthonormalization -> a posteriori check). */
#include "flexcms.h"

const char *const CmsRawKindNames[]  = {"constraint", "normal", "rigid", "attachment"};
const char *const CmsModeKindNames[] = {"rigid", "elastic", "boundary", "constraint", "normal"};

static PetscErrorCode ParseModeList(MPI_Comm comm, const char opt[], const char list[], PetscInt nf, PetscBool mark[]);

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
  r->cc_refactor    = PETSC_TRUE;
  r->max_rigid      = 6;
  r->rigid_check_tol = 1e-8;
  r->check          = PETSC_FALSE; /* opt-in: see -cms_check */
  r->shift          = 0;
  r->fmax           = 0;
  r->resid_tol      = 1e-3;
  r->allow_unconverged = PETSC_FALSE;
  r->sturm_count    = -1;
  r->fmin           = 0;
  r->output_shapes  = PETSC_TRUE;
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
  char      method[64];
  PetscBool has_en = PETSC_FALSE, has_dis = PETSC_FALSE;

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
  PetscCall(PetscOptionsBool("-cms_cc_refactor", "cc: factor K - sigma' M once more (sigma' = -lambda_nm / 10) when the shift is large against the retained eigenvalues", NULL, red->cc_refactor, &red->cc_refactor, NULL));
  PetscCall(PetscOptionsReal("-cms_rigid_check_tol", "cc: a geometric rigid motion is accepted if ||K phi|| <= tol ||K|| ||phi||", NULL, red->rigid_check_tol, &red->rigid_check_tol, NULL));
  PetscCall(PetscOptionsReal("-cms_fmax", "Compute every normal mode below this frequency (Hz), counted by a Sturm sequence (one extra factorization); overrides -cms_nmodes", NULL, red->fmax, &red->fmax, NULL));
  PetscCall(PetscOptionsReal("-cms_residual_tol", "A normal mode whose relative eigensolver residual exceeds this fails the run (exit 3)", NULL, red->resid_tol, &red->resid_tol, NULL));
  PetscCall(PetscOptionsBool("-cms_allow_unconverged", "Only warn when normal modes fail -cms_residual_tol", NULL, red->allow_unconverged, &red->allow_unconverged, NULL));
  PetscCall(PetscOptionsBool("-cms_check", "A posteriori check on the full model (K Phi, M Phi): residual of every final mode and orthogonality (off: /modes/residual -1)", NULL, red->check, &red->check, NULL));
  PetscCall(PetscOptionsReal("-cms_fmin", "Final modes below this frequency (Hz) are disabled in /modes/enabled (with -cms_fmax: the band [fmin, fmax])", NULL, red->fmin, &red->fmin, NULL));
  PetscCall(PetscOptionsString("-cms_enable", "Final modes enabled explicitly, 1-based as in the summary, e.g. 1-6,9 (wins over rigid and band)", NULL, red->enable_list, red->enable_list, sizeof(red->enable_list), &has_en));
  PetscCall(PetscOptionsString("-cms_disable", "Final modes disabled explicitly, 1-based, e.g. 9,13-15", NULL, red->disable_list, red->disable_list, sizeof(red->disable_list), &has_dis));
  PetscOptionsEnd();
  PetscCheck(red->nmodes >= 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_nmodes %" PetscInt_FMT " must be non-negative", red->nmodes);
  PetscCheck(red->block_size > 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_block_size %" PetscInt_FMT " must be positive", red->block_size);
  PetscCheck(red->rigid_tol >= 0 && red->rigid_tol < 1, red->comm, PETSC_ERR_USER_INPUT, "-cms_rigid_tol %g must lie in [0, 1)", (double)red->rigid_tol);
  PetscCheck(red->max_rigid >= 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_max_rigid %" PetscInt_FMT " must be non-negative (a free part has 6 rigid modes)", red->max_rigid);
  PetscCheck(red->dependent_tol >= 0 && red->dependent_tol < 1, red->comm, PETSC_ERR_USER_INPUT, "-cms_dependent_tol %g must lie in [0, 1)", (double)red->dependent_tol);
  PetscCheck(red->resid_tol > 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_residual_tol %g must be positive", (double)red->resid_tol);
  PetscCheck(red->rigid_check_tol > 0 && red->rigid_check_tol < 1, red->comm, PETSC_ERR_USER_INPUT, "-cms_rigid_check_tol %g must lie in (0, 1)", (double)red->rigid_check_tol);
  PetscCheck(red->fmax >= 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_fmax %g must be non-negative (Hz)", (double)red->fmax);
  PetscCheck(red->shift_rel > 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_shift_rel %g must be positive", (double)red->shift_rel);
  PetscCheck(red->fmin >= 0, red->comm, PETSC_ERR_USER_INPUT, "-cms_fmin %g must be non-negative (Hz)", (double)red->fmin);
  PetscCheck(!(red->fmax > 0 && red->fmin >= red->fmax), red->comm, PETSC_ERR_USER_INPUT, "-cms_fmin %g must be below -cms_fmax %g (Hz)", (double)red->fmin, (double)red->fmax);
  /* the syntax of the lists now, their range once the number of final modes is known */
  PetscCheck(!has_en || red->enable_list[0], red->comm, PETSC_ERR_USER_INPUT, "-cms_enable needs a list of mode numbers, e.g. 7,8,10-12");
  PetscCheck(!has_dis || red->disable_list[0], red->comm, PETSC_ERR_USER_INPUT, "-cms_disable needs a list of mode numbers, e.g. 9,13");
  PetscCall(ParseModeList(red->comm, "-cms_enable", red->enable_list, -1, NULL));
  PetscCall(ParseModeList(red->comm, "-cms_disable", red->disable_list, -1, NULL));
  PetscCall(CmsReductionSetType(red, method));
  /* the eigensolver's options now, not after the factorization (minutes on a large model);
     without normal modes they stay unread, so a stray one is reported as unused */
  if (red->eig_prefix && (red->nmodes > 0 || red->fmax > 0)) PetscCall(CmsEigenCheckOptions(red->comm, red->eig_prefix));
  /* and the factorizations' (every method factors K or K - sigma M; -cms_fmax one more for the
     Sturm count) */
  PetscCall(CmsFactorCheckOptions(red->comm, "factor_"));
  if (red->fmax > 0) PetscCall(CmsFactorCheckOptions(red->comm, "sturm_"));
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
      /* a relative residual of order 1 or more is no convergence problem: the factorization is
         not an inverse, i.e. the factored matrix is (numerically) singular */
      const char *why = rmax >= 1 ? "; a residual above 1 means the factored matrix is singular: a mechanism (parts joined at a point or a line), or a part not held by its supports and interfaces" : "";
      PetscCall(PetscFPrintf(red->comm, PETSC_STDERR, "flexcms: %s: %" PetscInt_FMT " normal mode(s) fail the residual tolerance %g (worst: raw mode %" PetscInt_FMT ", residual %g)%s\n", red->allow_unconverged ? "WARNING" : "error", nbad, (double)red->resid_tol, worst + 1, (double)rmax, why));
      PetscCheck(red->allow_unconverged, red->comm, PETSC_ERR_NOT_CONVERGED, "%" PetscInt_FMT " normal mode(s) not converged to -cms_residual_tol %g (%s)", nbad, (double)red->resid_tol,
                 rmax >= 1 ? "singular model: see above" : "tighten -fixed_eps_tol/-free_eps_tol, or accept with -cms_allow_unconverged");
    }
  }
  PetscCall(CmsStagePush(timer, CMS_STAGE_PROJECT));
  PetscCall(CmsReductionProject(red));
  PetscCall(CmsStagePop(timer));
  /* stages that are not asked for are not entered (the summary and the file show them skipped) */
  if (red->orthonormalize) {
    PetscCall(CmsStagePush(timer, CMS_STAGE_ORTHO));
    PetscCall(CmsReductionOrthonormalize(red));
    PetscCall(CmsStagePop(timer));
  } else PetscCall(CmsReductionRawAsFinal(red));
  PetscCall(CmsReductionSelectModes(red));
  if (red->check) {
    PetscCall(CmsStagePush(timer, CMS_STAGE_CHECK));
    PetscCall(CmsReductionCheck(red));
    PetscCall(CmsStagePop(timer));
  } else PetscCall(CmsReductionCheck(red)); /* the orthogonality from the reduced matrices only */
  PetscFunctionReturn(0);
}

/* A list of 1-based mode numbers and ranges, "7,8,10-12" (blanks allowed around items). With
   nf < 0 only the syntax is checked; else every number must lie in 1..nf and mark[j] is set for
   each listed mode. */
static PetscErrorCode ParseModeList(MPI_Comm comm, const char opt[], const char list[], PetscInt nf, PetscBool mark[])
{
  const char *c = list;

  PetscFunctionBeginUser;
  if (!list[0]) PetscFunctionReturn(0);
  while (1) {
    char *end;
    long  a, b;

    while (*c == ' ') c++;
    a = strtol(c, &end, 10);
    PetscCheck(end != c && (*c >= '0' && *c <= '9'), comm, PETSC_ERR_USER_INPUT, "%s %s: malformed list at \"%s\" (use 1-based mode numbers and ranges, e.g. 7,8,10-12)", opt, list, c);
    PetscCheck(a >= 1, comm, PETSC_ERR_USER_INPUT, "%s %s: mode %ld is out of range (mode numbers are 1-based, as in the summary table)", opt, list, a);
    c = end;
    b = a;
    while (*c == ' ') c++;
    if (*c == '-') {
      c++;
      while (*c == ' ') c++;
      b = strtol(c, &end, 10);
      PetscCheck(end != c && (*c >= '0' && *c <= '9'), comm, PETSC_ERR_USER_INPUT, "%s %s: malformed range at \"%s\" (e.g. 10-12)", opt, list, c);
      PetscCheck(b >= a, comm, PETSC_ERR_USER_INPUT, "%s %s: range %ld-%ld is empty (write the lower number first)", opt, list, a, b);
      c = end;
      while (*c == ' ') c++;
    }
    PetscCheck(*c == ',' || !*c, comm, PETSC_ERR_USER_INPUT, "%s %s: malformed list at \"%s\" (use 1-based mode numbers and ranges, e.g. 7,8,10-12)", opt, list, c);
    if (nf >= 0) {
      PetscCheck(b <= nf, comm, PETSC_ERR_USER_INPUT, "%s %s: mode %ld is out of range, the model has %" PetscInt_FMT " final modes (1..%" PetscInt_FMT ", as numbered in the summary table)", opt, list, b, nf, nf);
      for (long j = a; j <= b; j++) mark[j - 1] = PETSC_TRUE;
    }
    if (!*c) break;
    c++;
  }
  PetscFunctionReturn(0);
}

/* Mode list "3,5-7" of the set flags, for messages. */
static PetscErrorCode FormatModeList(PetscInt n, const PetscBool flag[], char buf[], size_t len)
{
  PetscFunctionBeginUser;
  buf[0] = 0;
  for (PetscInt j = 0; j < n; j++) {
    PetscInt k = j;
    char     b[48];
    if (!flag[j]) continue;
    while (k + 1 < n && flag[k + 1]) k++;
    if (k > j) PetscCall(PetscSNPrintf(b, sizeof(b), "%s%" PetscInt_FMT "-%" PetscInt_FMT, buf[0] ? "," : "", j + 1, k + 1));
    else PetscCall(PetscSNPrintf(b, sizeof(b), "%s%" PetscInt_FMT, buf[0] ? "," : "", j + 1));
    PetscCall(PetscStrlcat(buf, b, len));
    j = k;
  }
  PetscFunctionReturn(0);
}

/* /modes/enabled, in this order of precedence:
   1. default: rigid modes disabled, every other mode enabled;
   2. band: a mode below -cms_fmin or above -cms_fmax is disabled;
   3. -cms_disable: the listed modes are disabled;
   4. -cms_enable: the listed modes are enabled (also rigid and out-of-band ones).
   A mode may not be in both lists. Without orthonormalization a CMS basis (constraint,
   attachment or rigid vectors beside normal modes) has coupled coordinates (Mhat, Khat not
   diagonal): removing one would change the others, so such modes are never disabled; a request
   to do so is refused with a warning. Raw bases of normal modes only (modal; cb without
   interface) are eigenvectors, decoupled, and selectable. */
PetscErrorCode CmsReductionSelectModes(CmsReduction red)
{
  PetscInt   nf = red->nf;
  PetscBool *en, *dis, *refused, cms_raw = PETSC_FALSE;

  PetscFunctionBeginUser;
  red->nselect_ignored = 0;
  PetscCall(PetscCalloc3(PetscMax(nf, 1), &en, PetscMax(nf, 1), &dis, PetscMax(nf, 1), &refused));
  {
    PetscErrorCode ierr = ParseModeList(red->comm, "-cms_enable", red->enable_list, nf, en);
    PetscInt       both = -1;
    if (!ierr) ierr = ParseModeList(red->comm, "-cms_disable", red->disable_list, nf, dis);
    for (PetscInt j = 0; !ierr && j < nf && both < 0; j++)
      if (en[j] && dis[j]) both = j;
    if (ierr || both >= 0) PetscCall(PetscFree3(en, dis, refused)); /* no leak on the error path */
    PetscCall(ierr);
    PetscCheck(both < 0, red->comm, PETSC_ERR_USER_INPUT, "mode %" PetscInt_FMT " is in both -cms_enable %s and -cms_disable %s", both + 1, red->enable_list, red->disable_list);
  }
  if (!red->orthonormalize)
    for (PetscInt j = 0; j < red->nr; j++) cms_raw = (PetscBool)(cms_raw || red->raw_kind[j] == CMS_RAW_CONSTRAINT || red->raw_kind[j] == CMS_RAW_ATTACHMENT); /* eigenvectors (normal, rigid) are uncoupled */
  for (PetscInt j = 0; j < nf; j++) {
    PetscReal f  = PetscSqrtReal(PetscMax(red->lambda[j], 0.0)) / (2 * PETSC_PI);
    PetscBool on = (PetscBool)(red->kind[j] != CMS_MODE_RIGID);
    if ((red->fmin > 0 && f < red->fmin) || (red->fmax > 0 && f > red->fmax * (1 + 1e-8))) on = PETSC_FALSE;
    if (dis[j]) on = PETSC_FALSE;
    if (en[j]) on = PETSC_TRUE;
    if (!on && cms_raw) {
      refused[j] = PETSC_TRUE;
      red->nselect_ignored++;
      on = PETSC_TRUE;
    }
    red->enabled[j] = on;
  }
  if (red->nselect_ignored) {
    char buf[512];
    PetscCall(FormatModeList(nf, refused, buf, sizeof(buf)));
    PetscCall(PetscFPrintf(red->comm, PETSC_STDERR, "flexcms: WARNING: mode(s) %s NOT disabled: with -cms_orthonormalize false the final modes are the raw CMS vectors (constraint and normal modes), whose coordinates are coupled through Mhat and Khat, so disabling one would falsify the others; they are left enabled. Orthonormalize (the default) to select modes by -cms_fmin/-cms_fmax/-cms_disable.\n", buf));
  }
  PetscCall(PetscFree3(en, dis, refused));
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
  count -= red->nlag; /* each RBE3 multiplier adds one negative pivot (A - lambda B is a saddle point) */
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
