/* /modes/stress, /modes/strain, /modes/von_mises (-output_stress, -output_strain): the modal
   stresses and strains the body computed at the written nodes (schema in docs/user/output.md). */
#include "outputimpl.h"

/* A tensor dataset [nm][nodes][ncomp] of the selected components (-output_stress_components)
   from v [nm][nkeep][6]. */
static PetscErrorCode WriteTensor(CmsH5 h5, const CmsWriter *W, const char name[], const PetscReal v[], const char what[], const char units[])
{
  const CmsBodyStresses *st = &W->stress;
  PetscInt               nc = st->ncomp, n = st->nm * st->nkeep;
  PetscInt               g[3] = {st->nm, W->sel.nkeep_global, nc}, s[3] = {0, W->sel.keep_start, 0}, c[3] = {st->nm, st->nkeep, nc};
  PetscReal             *buf;
  char                   names[32] = "";

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(n * nc, 1), &buf));
  for (PetscInt i = 0; i < n; i++)
    for (PetscInt k = 0; k < nc; k++) buf[i * nc + k] = v[i * 6 + st->comp[k]];
  for (PetscInt k = 0; k < nc; k++) {
    if (k) PetscCall(PetscStrlcat(names, ",", sizeof(names)));
    PetscCall(PetscStrlcat(names, CmsStressComponentNames[st->comp[k]], sizeof(names)));
  }
  if (st->single) PetscCall(CmsH5WriteRealSingle(h5, name, 3, g, s, c, buf));
  else PetscCall(CmsH5WriteReal(h5, name, 3, g, s, c, buf));
  PetscCall(PetscFree(buf));
  PetscCall(CmsH5SetAttrString(h5, name, "layout", "[mode of /modes/stress_modes][node of /mesh][component of the attribute components]"));
  PetscCall(CmsH5SetAttrString(h5, name, "components", names));
  PetscCall(CmsH5SetAttrString(h5, name, "quantity", what));
  PetscCall(CmsH5SetAttrString(h5, name, "axes", "global"));
  PetscCall(CmsH5SetAttrString(h5, name, "units", units));
  PetscCall(CmsH5SetAttrString(h5, name, "averaging", "per node: the mean of the values at the node of every solid element (tet4, tet10, hex8, hex20, wedge6) that contains it, over all materials; B evaluated at the node, no extrapolation; NaN at a node of no solid element"));
  PetscCall(CmsH5SetAttrString(h5, name, "superposition", "value(t) = sum_k value[k] q_k(t), q the modal coordinates of the displacement (/modes/shapes)"));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsStressWrite(CmsH5 h5, const CmsWriter *W)
{
  const CmsBodyStresses *st = &W->stress;
  PetscInt               nk = st->nkeep;

  PetscFunctionBeginUser;
  if (!st->stress && !st->strain) PetscFunctionReturn(0);
  PetscCall(CmsH5WriteIntReplicated(h5, "/modes/stress_modes", 1, &st->nm, st->modes));
  PetscCall(CmsH5SetAttrString(h5, "/modes/stress_modes", "content", st->enabled_only ? "rows of /modes of the modes with stresses and strains: the enabled modes (-output_stress_modes enabled)" : "rows of /modes of the modes with stresses and strains: every final mode"));
  PetscCall(CmsH5WriteInt(h5, "/modes/stress_elements", 1, &W->sel.nkeep_global, &W->sel.keep_start, &nk, st->nelem));
  PetscCall(CmsH5SetAttrString(h5, "/modes/stress_elements", "content", "solid elements averaged at the node of /mesh (0: no stress or strain at the node, NaN written)"));
  if (st->stress) PetscCall(WriteTensor(h5, W, "/modes/stress", st->sigma, "Cauchy stress per unit modal coordinate", "stress units of the material options (-material_E) per unit modal coordinate"));
  if (st->strain) PetscCall(WriteTensor(h5, W, "/modes/strain", st->eps, "small strain per unit modal coordinate, engineering shear strains gamma_ij = 2 eps_ij", "1 per unit modal coordinate"));
  if (st->shells) { /* shells: fibre stresses */
    static const char *const fibre[3] = {"bottom", "mid", "top"};
    static const char *const where[3] = {"bottom fibre, z = -t/2 along the element normal", "mid-surface", "top fibre, z = +t/2 along the element normal"};
    char                     name[64], what[160];
    for (PetscInt f = 0; f < 3; f++) {
      PetscCall(PetscSNPrintf(name, sizeof(name), "/modes/shell_stress_%s", fibre[f]));
      PetscCall(PetscSNPrintf(what, sizeof(what), "plane-stress Cauchy stress of the shells per unit modal coordinate, %s", where[f]));
      PetscCall(WriteTensor(h5, W, name, &st->shell[f * st->nm * nk * 6], what, "stress units of the material options (-material_E) per unit modal coordinate"));
      PetscCall(CmsH5SetAttrString(h5, name, "averaging", "per node: the mean of the global tensors at the node of every shell element (tri3, quad4) that contains it; the element normal is the right-hand normal of its node order, so bottom and top mean the same side only where the shells are oriented alike; NaN at a node of no shell"));
    }
    PetscCall(CmsH5WriteInt(h5, "/modes/shell_stress_elements", 1, &W->sel.nkeep_global, &W->sel.keep_start, &nk, st->nshell));
    PetscCall(CmsH5SetAttrString(h5, "/modes/shell_stress_elements", "content", "shell elements averaged at the node of /mesh (0: NaN written)"));
  }
  if (st->stress && st->nbrows_global) { /* beams: section forces at the written ends */
    PetscInt g[3] = {st->nm, st->nbrows_global, 6}, s0[3] = {0, st->brow_start, 0}, c[3] = {st->nm, st->nbrows, 6};
    if (st->single) PetscCall(CmsH5WriteRealSingle(h5, "/modes/beam_forces", 3, g, s0, c, st->beam));
    else PetscCall(CmsH5WriteReal(h5, "/modes/beam_forces", 3, g, s0, c, st->beam));
    PetscCall(CmsH5WriteInt(h5, "/modes/beam_force_element", 1, &g[1], &s0[1], &c[1], st->beam_elem));
    PetscCall(CmsH5WriteInt(h5, "/modes/beam_force_node", 1, &g[1], &s0[1], &c[1], st->beam_node));
    PetscCall(CmsH5WriteInt(h5, "/modes/beam_force_end", 1, &g[1], &s0[1], &c[1], st->beam_end));
    PetscCall(CmsH5SetAttrString(h5, "/modes/beam_forces", "layout", "[mode of /modes/stress_modes][beam end: /modes/beam_force_element, _node, _end][component]"));
    PetscCall(CmsH5SetAttrString(h5, "/modes/beam_forces", "components", "N,Vy,Vz,T,My,Mz"));
    PetscCall(CmsH5SetAttrString(h5, "/modes/beam_forces", "axes", "element-local: x from the element's first node to its second, y the component of the orientation vector (-beam_<group>_v) normal to x, z = x cross y"));
    PetscCall(CmsH5SetAttrString(h5, "/modes/beam_forces", "quantity", "section force and moment resultants on the cross-section face of outward normal +x at the element end (N > 0 in tension), from the element end loads Ke u; one row per element end, not averaged"));
    PetscCall(CmsH5SetAttrString(h5, "/modes/beam_forces", "units", "force (N, Vy, Vz) and force x length (T, My, Mz) units of the model per unit modal coordinate"));
  }
  if (st->stress) { /* the von Mises equivalent, one dataset per mode for the XDMF attributes */
    char name[64];
    for (PetscInt j = 0; j < st->nm; j++) {
      PetscCall(PetscSNPrintf(name, sizeof(name), "/modes/von_mises/mode_%03" PetscInt_FMT, st->modes[j] + 1));
      if (st->single) PetscCall(CmsH5WriteRealSingle(h5, name, 1, &W->sel.nkeep_global, &W->sel.keep_start, &nk, &st->vm[j * nk]));
      else PetscCall(CmsH5WriteReal(h5, name, 1, &W->sel.nkeep_global, &W->sel.keep_start, &nk, &st->vm[j * nk]));
    }
    PetscCall(CmsH5SetAttrString(h5, "/modes/von_mises", "layout", "mode_NNN (NNN the mode number, from 1): [node of /mesh], the von Mises equivalent of /modes/stress, at a node of shells only the larger of the shells' bottom and top values (not superposable: compute it from the superposed tensor)"));
  }
  PetscFunctionReturn(0);
}

/* One summary line: what the result file holds of the stresses (nothing when none was asked). */
PetscErrorCode CmsStressSummary(const CmsWriter *W)
{
  const CmsBodyStresses *st = &W->stress;
  char                   comps[64] = "";

  PetscFunctionBeginUser;
  if (!st->stress && !st->strain) PetscFunctionReturn(0);
  for (PetscInt c = 0; c < st->ncomp; c++) {
    if (c) PetscCall(PetscStrlcat(comps, " ", sizeof(comps)));
    PetscCall(PetscStrlcat(comps, CmsStressComponentNames[st->comp[c]], sizeof(comps)));
  }
  PetscCall(PetscPrintf(W->comm, "  modal %s%s%s: %" PetscInt_FMT " %s modes at the %" PetscInt_FMT " written nodes, components %s, %s precision%s%s (/modes/stress_modes)\n", st->stress ? "stresses" : "",
                        st->stress && st->strain ? " and " : "", st->strain ? "strains" : "", st->nm, st->enabled_only ? "enabled" : "final", W->sel.nkeep_global, comps,
                        st->single ? "single" : "double", st->shells ? ", shell fibres bottom/mid/top" : "", st->nbrows_global ? ", beam section forces" : ""));
  PetscFunctionReturn(0);
}
