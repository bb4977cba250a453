/* The short summary on stdout: sizes, per-stage times, and per mode its frequency, kind and
   residual. */
#include "flexcms.h"

PetscErrorCode CmsSummaryPrint(MPI_Comm comm, CmsModel model, CmsReduction red, const CmsTimer *timer, PetscLogDouble t_total)
{
  PetscMPIInt size;
  char        blas[64], types[256] = "";

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(CmsBlasName(blas, sizeof(blas)));
  for (PetscInt t = 0; t < CMS_ELEM_NTYPES; t++)
    if (model->elem_type_count[t]) {
      char b[64];
      PetscCall(PetscSNPrintf(b, sizeof(b), "%s%" PetscInt_FMT " %s", types[0] ? ", " : "", model->elem_type_count[t], CmsElemTypeNames[t]));
      PetscCall(PetscStrlcat(types, b, sizeof(types)));
    }
  PetscCall(PetscPrintf(comm, "flexcms %s: %s on %d rank(s), BLAS: %s\n", FLEXCMS_VERSION, red->method, (int)size, blas));
  PetscCall(PetscPrintf(comm, "  mesh %s: %" PetscInt_FMT " nodes, %" PetscInt_FMT " elements (%s), mass %.6g\n", model->mesh_path, model->nnodes_global, model->nelems_global, types, (double)model->mass_total));
  {
    PetscInt cnt[CMS_RAW_NKINDS] = {0};
    char     raw[256] = "";
    for (PetscInt j = 0; j < red->nr; j++) cnt[red->raw_kind[j]]++;
    for (PetscInt k = 0; k < CMS_RAW_NKINDS; k++)
      if (cnt[k]) {
        char b[64];
        PetscCall(PetscSNPrintf(b, sizeof(b), "%s%" PetscInt_FMT " %s", raw[0] ? " + " : "", cnt[k], CmsRawKindNames[k]));
        PetscCall(PetscStrlcat(raw, b, sizeof(raw)));
      }
    PetscCall(PetscPrintf(comm, "  DOF: %" PetscInt_FMT " free, %" PetscInt_FMT " fixed, %" PetscInt_FMT " boundary; raw basis %" PetscInt_FMT " (%s), final %" PetscInt_FMT " modes\n", model->neq_global - model->nlag_global, model->nfixed_global, model->nboundary_global, red->nr, raw, red->nf));
    if (model->nlag_global) PetscCall(PetscPrintf(comm, "  RBE3: %" PetscInt_FMT " Lagrange-multiplier equations (6 per RBE3 spider; saddle-point factorizations, inertia checked)\n", model->nlag_global));
  }
  {
    char line[PETSC_MAX_PATH_LEN + 256];
    PetscCall(CmsOutputDescribe(line, sizeof(line)));
    if (line[0]) PetscCall(PetscPrintf(comm, "  %s\n", line));
  }
  PetscCall(PetscPrintf(comm, "  numeric factorizations: %" PetscInt_FMT " (%.3f s)\n", red->factor.n, red->factor.total));
  if (red->factor.phases) PetscCall(PetscPrintf(comm, "  factorization phases: analysis %.3f s (set-up, ordering, symbolic), numeric %.3f s\n", red->factor.analysis, red->factor.numeric));
  if (red->factor.stats) {
    PetscMPIInt size;
    PetscCallMPI(MPI_Comm_size(comm, &size));
    PetscCall(PetscPrintf(comm, "  factorization work: %.3e flops, %.3e on the busiest of %d rank(s)", (double)red->factor.flops, (double)red->factor.flops_busiest, (int)size));
    if (red->factor.phases && red->factor.numeric > 0) PetscCall(PetscPrintf(comm, " (%.1f GFLOP/s there in the numeric phase)", (double)(red->factor.flops_busiest / red->factor.numeric * 1e-9)));
    PetscCall(PetscPrintf(comm, ", %" PetscInt64_FMT " entries in the factors\n", red->factor.entries));
  }
  if (red->sturm_count >= 0) PetscCall(PetscPrintf(comm, "  -cms_fmax %g Hz: Sturm count %" PetscInt_FMT " eigenvalues below it, all computed\n", (double)red->fmax, red->sturm_count));
  if (red->shift != 0) PetscCall(PetscPrintf(comm, "  shift sigma = %.6e (rad/s)^2\n", (double)red->shift));
  PetscCall(PetscPrintf(comm, "  stage times [s]:"));
  for (PetscInt s = 0; s < CMS_NSTAGES; s++)
    if (timer->ran[s]) PetscCall(PetscPrintf(comm, " %s %.3f,", CmsStageNames[s], timer->wall[s]));
  PetscCall(PetscPrintf(comm, " total %.3f\n", t_total));
  {
    char skipped[256] = "";
    for (PetscInt s = 0; s < CMS_NSTAGES; s++)
      if (!timer->ran[s]) {
        if (skipped[0]) PetscCall(PetscStrlcat(skipped, ", ", sizeof(skipped)));
        PetscCall(PetscStrlcat(skipped, CmsStageNames[s], sizeof(skipped)));
      }
    if (skipped[0]) PetscCall(PetscPrintf(comm, "  skipped (not asked for or not applicable): %s\n", skipped));
  }
  {
    PetscReal rmax = 0;
    PetscInt  nn   = 0;
    for (PetscInt j = 0; j < red->nr; j++)
      if (red->raw_kind[j] == CMS_RAW_NORMAL) {
        rmax = PetscMax(rmax, red->raw_resid[j]);
        nn++;
      }
    if (nn) PetscCall(PetscPrintf(comm, "  eigensolver: %" PetscInt_FMT " normal modes, max relative residual %.3e, %" PetscInt_FMT " restarts\n", nn, (double)rmax, red->eig_its));
  }
  if (red->attach_its > 0) PetscCall(PetscPrintf(comm, "  attachment modes: flexibility converged in %" PetscInt_FMT " iterations\n", red->attach_its));
  if (red->orthonormalize && red->check) PetscCall(PetscPrintf(comm, "  orthogonality: max|Phi'M Phi - I| = %.3e, max|Phi'K Phi - Lambda|/max(lambda) = %.3e; rigid modes %" PetscInt_FMT ", dependent removed %" PetscInt_FMT "\n", (double)red->orth_mass, (double)red->orth_stiff, red->nrigid, red->ndependent));
  else if (red->orthonormalize) PetscCall(PetscPrintf(comm, "  orthogonality (reduced matrices, Q'Mhat Q; full model with -cms_check): max|Phi'M Phi - I| = %.3e, max|Phi'K Phi - Lambda|/max(lambda) = %.3e; rigid modes %" PetscInt_FMT ", dependent removed %" PetscInt_FMT "\n", (double)red->orth_mass, (double)red->orth_stiff, red->nrigid, red->ndependent));
  {
    PetscInt non = 0;
    for (PetscInt j = 0; j < red->nf; j++) non += red->enabled[j] ? 1 : 0;
    if (red->fmin > 0 || red->fmax > 0 || red->enable_list[0] || red->disable_list[0]) {
      char band[128] = "";
      if (red->fmax > 0) PetscCall(PetscSNPrintf(band, sizeof(band), "band [%g, %g] Hz; ", (double)red->fmin, (double)red->fmax));
      else if (red->fmin > 0) PetscCall(PetscSNPrintf(band, sizeof(band), "band [%g, inf) Hz; ", (double)red->fmin));
      PetscCall(PetscPrintf(comm, "  mode selection: %s-cms_disable %s; -cms_enable %s: %" PetscInt_FMT " of %" PetscInt_FMT " modes enabled%s\n", band, red->disable_list[0] ? red->disable_list : "-", red->enable_list[0] ? red->enable_list : "-", non, red->nf, red->nselect_ignored ? " (disabling refused on the raw CMS basis: see the WARNING)" : ""));
    } else PetscCall(PetscPrintf(comm, "  mode selection: default (rigid modes disabled): %" PetscInt_FMT " of %" PetscInt_FMT " modes enabled\n", non, red->nf));
  }
  PetscCall(PetscPrintf(comm, "  %5s %16s %-10s %-7s %12s\n", "mode", "frequency [Hz]", "kind", "enabled", "residual"));
  for (PetscInt j = 0; j < red->nf; j++) {
    PetscReal f = PetscSqrtReal(PetscMax(red->lambda[j], 0.0)) / (2 * PETSC_PI);
    if (red->residual[j] >= 0) PetscCall(PetscPrintf(comm, "  %5" PetscInt_FMT " %16.8g %-10s %-7s %12.3e\n", j + 1, (double)f, CmsModeKindNames[red->kind[j]], red->enabled[j] ? "yes" : "no", (double)red->residual[j]));
    else PetscCall(PetscPrintf(comm, "  %5" PetscInt_FMT " %16.8g %-10s %-7s %12s\n", j + 1, (double)f, CmsModeKindNames[red->kind[j]], red->enabled[j] ? "yes" : "no", "-"));
  }
  PetscFunctionReturn(0);
}
