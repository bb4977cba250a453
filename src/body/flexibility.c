/* Interface compliance kept by the enabled modes (docs/theory/effective-mass.md). Disabling a
   non-rigid final mode removes its flexibility: the enabled set is stiffer at the interface than
   the reduced model, which (Craig-Bampton, Craig-Chang) reproduces the static interface
   compliance exactly. In the final basis (Phi^T M Phi = I, Phi^T K Phi = Lambda) a
   self-equilibrated load f on the boundary DOF has the generalized load g = Phi_b^T f and the
   compliance
     c_all = sum_{k non-rigid} g_k^2 / lambda_k,   c_en = sum_{k non-rigid, enabled} g_k^2 / lambda_k,
   and the fraction kept is c_en / c_all. One load pattern per boundary DOF j: the unit load e_j,
   on a part without rigid modes as it is (CMS_EQUIL_NONE); on a free part equilibrated by the
   reaction spread rigidly over the boundary DOF of the other interface nodes, r = R_o y with
   R_o^T r = -R_b(j,:)^T (CMS_EQUIL_REACTIONS); when the other nodes cannot carry a general
   reaction (one attachment point) by inertia relief, which leaves g_k of every non-rigid mode
   as it is and removes the rigid components (CMS_EQUIL_INERTIA). */
#include "flexcms/private/bodyimpl.h"

static const char *const comp_names[6] = {"x", "y", "z", "rx", "ry", "rz"};

/* y = -A^{-1} h by the eigen-decomposition of the symmetric 6 x 6 A (in place); false when A is
   singular to 1e-10 of its largest eigenvalue. */
static PetscErrorCode SolveReaction(PetscReal A[36], const PetscReal h[6], PetscReal y[6], PetscBool *ok)
{
  PetscReal w[6], wmax = 0, t[6];

  PetscFunctionBeginUser;
  PetscCall(CmsDenseSymEig(6, A, w));
  for (PetscInt i = 0; i < 6; i++) wmax = PetscMax(wmax, PetscAbsReal(w[i]));
  *ok = (PetscBool)(wmax > 0 && w[0] > 1e-10 * wmax);
  if (!*ok) PetscFunctionReturn(0);
  for (PetscInt i = 0; i < 6; i++) {
    t[i] = 0;
    for (PetscInt r = 0; r < 6; r++) t[i] += A[r + 6 * i] * h[r];
    t[i] /= w[i];
  }
  for (PetscInt r = 0; r < 6; r++) {
    y[r] = 0;
    for (PetscInt i = 0; i < 6; i++) y[r] -= A[r + 6 * i] * t[i];
  }
  PetscFunctionReturn(0);
}

/* The warning: per interface node below the threshold its lowest fraction and direction. */
static PetscErrorCode Warn(CmsBody body, const CmsBodyModel *bm, const char disabled[])
{
  CmsBodyFlexibility *fl = &body->fl;
  char                msg[1024] = "";
  PetscInt            nlow = 0;

  PetscFunctionBeginUser;
  for (PetscInt j = 0; j < fl->npat; j++) {
    PetscInt  w = j;
    PetscBool first = PETSC_TRUE;
    for (PetscInt i = 0; i < j; i++) first = (PetscBool)(first && fl->node_id[i] != fl->node_id[j]);
    if (!first) continue;
    for (PetscInt i = j; i < fl->npat; i++)
      if (fl->node_id[i] == fl->node_id[j] && fl->fraction[i] < fl->fraction[w]) w = i;
    if (!(fl->fraction[w] < fl->warn)) continue;
    if (nlow++ < 8) {
      char b[160];
      PetscCall(PetscSNPrintf(b, sizeof(b), "%snode %" PetscInt_FMT "%s%s%s %.1f%% (%s)", msg[0] ? ", " : "", fl->node_id[w], fl->attach[w] >= 0 ? " (" : "", fl->attach[w] >= 0 ? bm->parts.spider[fl->attach[w]].group : "", fl->attach[w] >= 0 ? ")" : "", (double)(100 * fl->fraction[w]), comp_names[fl->comp[w]]));
      PetscCall(PetscStrlcat(msg, b, sizeof(msg)));
    }
  }
  if (nlow > 8) PetscCall(PetscStrlcat(msg, ", ...", sizeof(msg)));
  if (nlow) PetscCall(PetscFPrintf(bm->comm, PETSC_STDERR, "flexcms: WARNING: the disabled non-rigid mode(s) %s carry static interface flexibility: the enabled modes keep only %s of the compliance under a unit load (below -cms_flexibility_warn %g); the enabled model is stiffer at its interface than the part. Enable them (-cms_enable) or compute fewer fixed-boundary modes instead (-cms_nmodes): see docs/user/mode-selection.md\n", disabled, msg, (double)fl->warn));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyComputeFlexibility(CmsBody body, const CmsBodyModel *bm, const CmsReductionModes *modes, const CmsBodyBoundary *b)
{
  CmsBodyFlexibility *fl = &body->fl;
  PetscInt            nf = modes->nf, nb = b->nb, ndis = 0;
  PetscReal          *Rb, *An, *Pn, *Ptot, Atot[36] = {0};
  PetscInt           *slot;
  char                disabled[256] = "";

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < nf; k++)
    if (modes->kind[k] != CMS_MODE_RIGID && !modes->enabled[k]) {
      char s[24];
      if (ndis++ < 12) {
        PetscCall(PetscSNPrintf(s, sizeof(s), "%s%" PetscInt_FMT, disabled[0] ? "," : "", k + 1));
        PetscCall(PetscStrlcat(disabled, s, sizeof(disabled)));
      } else if (ndis == 13) PetscCall(PetscStrlcat(disabled, ",...", sizeof(disabled)));
    }
  if (!ndis || !modes->orthonormalized) PetscFunctionReturn(0); /* a raw basis is never disabled */
  if (!nb || !bm->info.coordinates) {
    PetscCall(PetscFPrintf(bm->comm, PETSC_STDERR, "flexcms: WARNING: %" PetscInt_FMT " non-rigid mode(s) disabled (%s); the interface compliance they carry is not measured: %s\n", ndis, disabled, nb ? "the model has no node positions" : "the model has no interface DOF (-interface)"));
    PetscFunctionReturn(0);
  }
  PetscCall(PetscMalloc4(nb, &body->fl_node, nb, &body->fl_comp, nb, &body->fl_attach, nb, &body->fl_equil));
  PetscCall(PetscMalloc3(nb, &body->fl_all, nb, &body->fl_en, nb, &body->fl_frac));
  PetscCall(PetscMalloc4(6 * nb, &Rb, nb, &slot, 36 * nb, &An, 6 * PetscMax(nf, 1) * nb, &Pn));
  PetscCall(CmsBodyBoundaryRigid(b, b->ref, Rb));
  /* per interface node n (slot: its first boundary DOF) A_n = R_n^T R_n and P_n = R_n^T Phi_n,
     and their sums over all nodes: the other nodes' A_o = A - A_n, and the reaction's share of
     g, sum_{i in o} (R_b(i,:) y) Phi_b(i,:) = (P - P_n)^T y */
  PetscCall(PetscArrayzero(An, 36 * nb));
  PetscCall(PetscArrayzero(Pn, 6 * nf * nb));
  for (PetscInt j = 0; j < nb; j++) {
    slot[j] = j;
    for (PetscInt i = 0; i < j; i++)
      if (b->node_id[i] == b->node_id[j]) {
        slot[j] = slot[i];
        break;
      }
  }
  for (PetscInt i = 0; i < nb; i++)
    for (PetscInt r = 0; r < 6; r++) {
      for (PetscInt q = 0; q < 6; q++) An[36 * slot[i] + r + 6 * q] += Rb[6 * i + r] * Rb[6 * i + q];
      for (PetscInt k = 0; k < nf; k++) Pn[6 * nf * slot[i] + r + 6 * k] += Rb[6 * i + r] * b->Phib[i * nf + k];
    }
  for (PetscInt j = 0; j < nb; j++)
    if (slot[j] == j)
      for (PetscInt r = 0; r < 36; r++) Atot[r] += An[36 * j + r];
  PetscCall(PetscCalloc1(6 * PetscMax(nf, 1), &Ptot));
  for (PetscInt j = 0; j < nb; j++)
    if (slot[j] == j)
      for (PetscInt r = 0; r < 6 * nf; r++) Ptot[r] += Pn[6 * nf * j + r];
  fl->min_fraction = 1;
  for (PetscInt j = 0; j < nb; j++) {
    CmsEquilibration eq = CMS_EQUIL_NONE;
    PetscReal        call = 0, cen = 0, y[6] = {0, 0, 0, 0, 0, 0};
    if (modes->nrigid > 0) {
      PetscReal A[36];
      PetscBool ok;
      for (PetscInt r = 0; r < 36; r++) A[r] = Atot[r] - An[36 * slot[j] + r]; /* R_o^T R_o */
      PetscCall(SolveReaction(A, &Rb[6 * j], y, &ok));
      eq = ok ? CMS_EQUIL_REACTIONS : CMS_EQUIL_INERTIA; /* inertia relief: the rigid components are dropped below */
      if (!ok) for (PetscInt r = 0; r < 6; r++) y[r] = 0;
    }
    for (PetscInt k = 0; k < nf; k++) {
      PetscReal gk = b->Phib[j * nf + k];
      for (PetscInt r = 0; r < 6; r++) gk += (Ptot[r + 6 * k] - Pn[6 * nf * slot[j] + r + 6 * k]) * y[r];
      if (modes->kind[k] == CMS_MODE_RIGID || !(modes->lambda[k] > 0)) continue;
      gk = gk * gk / (modes->lambda[k] * modes->gen_mass[k]);
      call += gk;
      if (modes->enabled[k]) cen += gk;
    }
    body->fl_node[j]   = b->node_id[j];
    body->fl_comp[j]   = b->comp[j];
    body->fl_attach[j] = b->attach[j];
    body->fl_equil[j]  = eq;
    body->fl_all[j]    = call;
    body->fl_en[j]     = cen;
    body->fl_frac[j]   = call > 0 ? cen / call : 1;
    fl->min_fraction   = PetscMin(fl->min_fraction, body->fl_frac[j]);
  }
  PetscCall(PetscFree(Ptot));
  PetscCall(PetscFree4(Rb, slot, An, Pn));
  fl->have     = PETSC_TRUE;
  fl->npat     = nb;
  fl->node_id  = body->fl_node;
  fl->comp     = body->fl_comp;
  fl->attach   = body->fl_attach;
  fl->equil    = body->fl_equil;
  fl->c_all    = body->fl_all;
  fl->c_en     = body->fl_en;
  fl->fraction = body->fl_frac;
  PetscCall(Warn(body, bm, disabled));
  PetscFunctionReturn(0);
}
