/* The short summary on stdout: the run, the model, what was written, the stage times, then the
   reduction's own view (CmsReductionView): factorizations, eigensolver, orthogonality and per mode
   its frequency, kind and residual. */
#include "outputimpl.h"

static PetscErrorCode SummaryModel(const CmsWriter *W)
{
  char types[256] = "";

  PetscFunctionBeginUser;
  for (PetscInt t = 0; t < CMS_ELEM_NTYPES; t++)
    if (W->el.type_count[t]) {
      char b[64];
      PetscCall(PetscSNPrintf(b, sizeof(b), "%s%" PetscInt_FMT " %s", types[0] ? ", " : "", W->el.type_count[t], CmsElemTypeNames[t]));
      PetscCall(PetscStrlcat(types, b, sizeof(types)));
    }
  PetscCall(PetscPrintf(W->comm, "  mesh %s: %" PetscInt_FMT " nodes, %" PetscInt_FMT " elements (%s), mass %.6g\n", W->info.mesh_path, W->nodes.nglobal, W->el.nglobal, types, (double)W->info.mass_total));
  if (W->info.nparts > 1) PetscCall(PetscPrintf(W->comm, "  connected parts: %" PetscInt_FMT " (not joined by elements or spiders)\n", W->info.nparts));
  PetscCall(PetscPrintf(W->comm, "  DOF: %" PetscInt_FMT " free, %" PetscInt_FMT " fixed, %" PetscInt_FMT " boundary\n", W->eqs.nglobal - W->eqs.nlag_global, W->eqs.nfixed_global, W->eqs.nboundary_global));
  if (W->info.deck_report) { /* an input deck: what it set, what differs from its own solver */
    char *copy, *save = NULL;
    PetscCall(PetscStrallocpy(W->info.deck_report, &copy));
    for (char *line = strtok_r(copy, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) PetscCall(PetscPrintf(W->comm, "  deck: %s\n", line));
    PetscCall(PetscFree(copy));
  }
  if (W->eqs.nlag_global) PetscCall(PetscPrintf(W->comm, "  RBE3: %" PetscInt_FMT " Lagrange-multiplier equations (6 per RBE3 spider; saddle-point factorizations, inertia checked)\n", W->eqs.nlag_global));
  PetscCall(PetscPrintf(W->comm, "  output: %" PetscInt_FMT " of %" PetscInt_FMT " nodes (%s)%s%s%s\n", W->sel.nkeep_global, W->nodes.nglobal, W->sel.subset ? W->sel.groups : "all", W->opts->xdmf ? ", XDMF sidecar" : "", W->opts->mbdyn ? ", MBDyn FEM file " : "", W->opts->mbdyn ? W->opts->mbdyn_path : ""));
  PetscFunctionReturn(0);
}

static PetscErrorCode SummaryStages(const CmsWriter *W)
{
  char line[1024] = "  stage times [s]:", skipped[256] = "";

  PetscFunctionBeginUser;
  for (PetscInt s = 0; s < CMS_NSTAGES; s++) {
    char b[64];
    if (W->stages.ran[s]) {
      PetscCall(PetscSNPrintf(b, sizeof(b), " %s %.3f,", CmsStageNames[s], W->stages.wall[s]));
      PetscCall(PetscStrlcat(line, b, sizeof(line)));
    } else {
      if (skipped[0]) PetscCall(PetscStrlcat(skipped, ", ", sizeof(skipped)));
      PetscCall(PetscStrlcat(skipped, CmsStageNames[s], sizeof(skipped)));
    }
  }
  PetscCall(PetscPrintf(W->comm, "%s total %.3f\n", line, W->t_total));
  if (skipped[0]) PetscCall(PetscPrintf(W->comm, "  skipped (not asked for or not applicable): %s\n", skipped));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsSummaryPrint(MPI_Comm comm, const CmsOutputOptions *opts, CmsModel model, CmsReduction red, CmsBody body, PetscLogDouble t_total)
{
  CmsWriter   W;
  PetscMPIInt size;
  PetscViewer viewer;
  char        blas[64];

  PetscFunctionBeginUser;
  PetscCall(CmsWriterGet(opts, model, red, body, t_total, &W));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(CmsBlasName(blas, sizeof(blas)));
  PetscCall(PetscPrintf(comm, "flexcms %s: %s on %d rank(s), BLAS: %s\n", FLEXCMS_VERSION, W.rinfo.type, (int)size, blas));
  PetscCall(SummaryModel(&W));
  PetscCall(SummaryStages(&W));
  PetscCall(PetscViewerASCIIGetStdout(comm, &viewer));
  PetscCall(PetscViewerASCIIPushTab(viewer));
  PetscCall(CmsReductionView(red, viewer));
  PetscCall(CmsParticipationSummary(&W));
  PetscCall(CmsStressSummary(&W));
  PetscCall(PetscViewerASCIIPopTab(viewer));
  PetscFunctionReturn(0);
}
