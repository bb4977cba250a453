/* The modal effective mass (/effective_mass) and the interface compliance kept by the enabled
   modes (/flexibility), computed by the body layer (src/body/effmass.c, flexibility.c): their
   datasets (docs/user/output.md) and their part of the summary. */
#include "outputimpl.h"

static const char *const dir_names[6] = {"x", "y", "z", "rx", "ry", "rz"};

/* How the unit loads are balanced (CmsEquilibration), for the summary. */
static const char *const balance[] = {"unit loads on the supported part", "balanced at the other interface nodes", "balanced by inertia relief"};

#define CMS_SUMMARY_MAX_ROWS 40 /* modes listed in the summary's effective-mass table */
#define CMS_SUMMARY_MAX_NODES 12 /* interface nodes listed in the compliance lines */

/* Cumulative fraction [n][6] of eff (row-major) of the diagonal of Mrr (-1 where it is zero). */
static PetscErrorCode Cumulative(PetscInt n, const PetscReal eff[], const PetscReal Mrr[], PetscReal cum[])
{
  PetscFunctionBeginUser;
  for (PetscInt d = 0; d < 6; d++) {
    PetscReal s = 0, ref = Mrr[7 * d];
    PetscBool on = (PetscBool)(ref > 1e-12 * PetscMax(Mrr[0], Mrr[7]));
    for (PetscInt k = 0; k < n; k++) {
      s += eff[6 * k + d];
      cum[6 * k + d] = on ? s / ref : -1;
    }
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteTable(CmsH5 h5, const char grp[], PetscInt n, const PetscReal L[], const PetscReal eff[], const PetscReal Mrr[])
{
  PetscInt   d2[2] = {n, 6}, d6[2] = {6, 6};
  PetscReal *cum;
  char       name[128];

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(6 * PetscMax(n, 1), &cum));
  PetscCall(Cumulative(n, eff, Mrr, cum));
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s/participation", grp));
  PetscCall(CmsH5WriteRealReplicated(h5, name, 2, d2, L));
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s/effective_mass", grp));
  PetscCall(CmsH5WriteRealReplicated(h5, name, 2, d2, eff));
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s/cumulative_fraction", grp));
  PetscCall(CmsH5WriteRealReplicated(h5, name, 2, d2, cum));
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s/rigid_mass", grp));
  PetscCall(CmsH5WriteRealReplicated(h5, name, 2, d6, Mrr));
  PetscCall(PetscFree(cum));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsParticipationWrite(CmsH5 h5, const CmsWriter *W)
{
  const CmsBodyEffectiveMass *em = &W->em;
  const CmsBodyFlexibility   *fl = &W->fl;

  PetscFunctionBeginUser;
  if (em->fixed || em->final) {
    PetscInt sup = em->supported;
    PetscCall(CmsH5SetAttrString(h5, "/effective_mass", "directions", "x,y,z,rx,ry,rz"));
    PetscCall(CmsH5SetAttrReal(h5, "/effective_mass", "warn_fraction", 1, &em->warn));
    PetscCall(CmsH5SetAttrInt(h5, "/effective_mass", "supported", 1, &sup));
    PetscCall(CmsH5SetAttrReal(h5, "/effective_mass", "retained_fraction", 6, em->fraction));
  }
  if (em->note[0]) PetscCall(CmsH5SetAttrString(h5, "/effective_mass", "note", em->note));
  if (em->fixed) {
    PetscInt d6[2] = {6, 6};
    PetscCall(WriteTable(h5, "/effective_mass/fixed_interface", em->nq, em->q_L, em->q_eff, em->q_Mrr));
    PetscCall(CmsH5WriteRealReplicated(h5, "/effective_mass/fixed_interface/residual_mass", 2, d6, em->q_resid));
    PetscCall(CmsH5WriteRealReplicated(h5, "/effective_mass/fixed_interface/frequency", 1, &em->nq, em->q_freq));
    PetscCall(CmsH5SetAttrReal(h5, "/effective_mass/fixed_interface", "reference_point", 3, em->ref));
  }
  if (em->final) {
    PetscCall(WriteTable(h5, "/effective_mass/modes", em->nf, em->f_L, em->f_eff, em->f_Mrr));
    PetscCall(CmsH5SetAttrReal(h5, "/effective_mass/modes", "centre_of_mass", 3, em->cm));
  }
  if (fl->have) {
    PetscInt     n = fl->npat;
    const char **eq;
    PetscCall(PetscMalloc1(PetscMax(n, 1), &eq));
    for (PetscInt j = 0; j < n; j++) eq[j] = CmsEquilibrationNames[fl->equil[j]];
    PetscCall(CmsH5WriteIntReplicated(h5, "/flexibility/node_id", 1, &n, fl->node_id));
    PetscCall(CmsH5WriteIntReplicated(h5, "/flexibility/component", 1, &n, fl->comp));
    PetscCall(CmsH5WriteStrings(h5, "/flexibility/equilibration", n, eq));
    PetscCall(CmsH5WriteRealReplicated(h5, "/flexibility/compliance_all", 1, &n, fl->c_all));
    PetscCall(CmsH5WriteRealReplicated(h5, "/flexibility/compliance_enabled", 1, &n, fl->c_en));
    PetscCall(CmsH5WriteRealReplicated(h5, "/flexibility/fraction", 1, &n, fl->fraction));
    PetscCall(CmsH5SetAttrReal(h5, "/flexibility", "warn_fraction", 1, &fl->warn));
    PetscCall(CmsH5SetAttrReal(h5, "/flexibility", "min_fraction", 1, &fl->min_fraction));
    PetscCall(PetscFree(eq));
  }
  PetscFunctionReturn(0);
}

/* "x 41.2%, y ..." of the six values (skipping the undefined ones, < 0). */
static PetscErrorCode Percentages(const PetscReal v[6], char buf[], size_t len)
{
  PetscFunctionBeginUser;
  buf[0] = 0;
  for (PetscInt d = 0; d < 6; d++) {
    char b[32];
    if (v[d] < 0) continue;
    PetscCall(PetscSNPrintf(b, sizeof(b), "%s%s %.1f%%", buf[0] ? ", " : "", dir_names[d], (double)(100 * v[d])));
    PetscCall(PetscStrlcat(buf, b, len));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode SummaryTable(MPI_Comm comm, PetscInt n, const PetscReal freq[], const PetscReal eff[], const PetscReal Mrr[])
{
  PetscReal *cum;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(6 * PetscMax(n, 1), &cum));
  PetscCall(Cumulative(n, eff, Mrr, cum));
  PetscCall(PetscPrintf(comm, "  %5s %16s %8s %8s %8s %8s %8s %8s   cumulative %% of the rigid mass\n", "mode", "frequency [Hz]", "x", "y", "z", "rx", "ry", "rz"));
  for (PetscInt k = 0; k < n; k++) {
    char line[256], b[16];
    if (k == CMS_SUMMARY_MAX_ROWS && n > CMS_SUMMARY_MAX_ROWS + 1) {
      PetscCall(PetscPrintf(comm, "  %5s (%" PetscInt_FMT " more rows in /effective_mass)\n", "...", n - CMS_SUMMARY_MAX_ROWS - 1));
      k = n - 1;
    }
    PetscCall(PetscSNPrintf(line, sizeof(line), "  %5" PetscInt_FMT " %16.8g", k + 1, (double)freq[k]));
    for (PetscInt d = 0; d < 6; d++) {
      if (cum[6 * k + d] < 0) PetscCall(PetscSNPrintf(b, sizeof(b), " %8s", "-"));
      else PetscCall(PetscSNPrintf(b, sizeof(b), " %8.2f", (double)(100 * cum[6 * k + d])));
      PetscCall(PetscStrlcat(line, b, sizeof(line)));
    }
    PetscCall(PetscPrintf(comm, "%s\n", line));
  }
  PetscCall(PetscFree(cum));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsParticipationSummary(const CmsWriter *W)
{
  const CmsBodyEffectiveMass *em = &W->em;
  const CmsBodyFlexibility   *fl = &W->fl;
  MPI_Comm                    comm = W->comm;
  char                        buf[256];

  PetscFunctionBeginUser;
  if (em->fixed) {
    PetscReal res[6];
    for (PetscInt d = 0; d < 6; d++) res[d] = em->fraction[d] < 0 ? -1 : em->q_resid[7 * d] / em->q_Mrr[7 * d];
    PetscCall(PetscPrintf(comm, "  effective mass of the fixed-boundary modes, interface rigid motion about (%g, %g, %g), rigid mass %.6g:\n", (double)em->ref[0], (double)em->ref[1], (double)em->ref[2], (double)em->q_Mrr[0]));
    PetscCall(SummaryTable(comm, em->nq, em->q_freq, em->q_eff, em->q_Mrr));
    PetscCall(Percentages(res, buf, sizeof(buf)));
    PetscCall(PetscPrintf(comm, "  residual mass (constraint modes): %s\n", buf));
  } else if (em->final && em->supported) {
    PetscCall(PetscPrintf(comm, "  effective mass of the modes, rigid motion about the centre of mass (%g, %g, %g) of the free DOF, mass %.6g:\n", (double)em->cm[0], (double)em->cm[1], (double)em->cm[2], (double)em->f_Mrr[0]));
    PetscCall(SummaryTable(comm, em->nf, W->modes.frequency, em->f_eff, em->f_Mrr));
  }
  if (em->final && !(em->supported && !em->fixed)) {
    PetscReal fr[6];
    for (PetscInt d = 0; d < 6; d++) {
      PetscReal s = 0;
      for (PetscInt k = 0; k < em->nf; k++) s += em->f_eff[6 * k + d];
      fr[d] = em->f_Mrr[7 * d] > 0 ? s / em->f_Mrr[7 * d] : -1;
    }
    PetscCall(Percentages(fr, buf, sizeof(buf)));
    PetscCall(PetscPrintf(comm, "  effective mass of the final modes about the centre of mass (%g, %g, %g), mass %.6g: %s\n", (double)em->cm[0], (double)em->cm[1], (double)em->cm[2], (double)em->f_Mrr[0], buf));
  }
  if (em->note[0]) PetscCall(PetscPrintf(comm, "  effective mass: %s\n", em->note));
  if (fl->have) {
    PetscInt nodes = 0;
    PetscCall(PetscPrintf(comm, "  interface compliance kept by the enabled modes (unit load per boundary DOF; minimum %.1f%%, warning below %.1f%%):\n", (double)(100 * fl->min_fraction), (double)(100 * fl->warn)));
    for (PetscInt j = 0; j < fl->npat; j++) {
      PetscReal v[6] = {-1, -1, -1, -1, -1, -1};
      PetscBool first = PETSC_TRUE;
      for (PetscInt i = 0; i < j; i++) first = (PetscBool)(first && fl->node_id[i] != fl->node_id[j]);
      if (!first) continue;
      if (nodes++ == CMS_SUMMARY_MAX_NODES) {
        PetscCall(PetscPrintf(comm, "    ... (every load pattern in /flexibility)\n"));
        break;
      }
      for (PetscInt i = j; i < fl->npat; i++)
        if (fl->node_id[i] == fl->node_id[j]) v[fl->comp[i]] = fl->fraction[i];
      PetscCall(Percentages(v, buf, sizeof(buf)));
      PetscCall(PetscPrintf(comm, "    node %" PetscInt_FMT "%s%s, %s: %s\n", fl->node_id[j], fl->attach[j] >= 0 ? " " : "", fl->attach[j] >= 0 ? W->parts.spider[fl->attach[j]].group : "", balance[fl->equil[j]], buf));
    }
  }
  PetscFunctionReturn(0);
}
