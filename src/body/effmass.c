/* Modal effective mass (docs/theory/effective-mass.md): how much of the part's rigid-body mass
   the retained modes carry, per direction x, y, z, rx, ry, rz.

   Craig-Bampton (the raw basis T = [Psi Phi_q], constraint columns first): with R_b (nb x 6) the
   rigid motions of the interface DOF about the interface reference point p and the reduced mass
   blocks Mhat_bb = Psi^T M Psi, Mhat_qb = Phi_q^T M Psi (Phi_q taken as the Ritz vectors of its
   own span, M-orthonormal, see RitzModes),
     M_rr = R_b^T Mhat_bb R_b                rigid mass of the part about p
     L    = Mhat_qb R_b                      participation factors of the fixed-boundary modes
     m_eff,k = L_k^T L_k / m_k               effective mass of mode k (m_k = 1 for the Ritz vectors)
     M_res = M_rr - sum_k m_eff,k            residual mass, carried by the constraint modes.
   With every interior mode kept, sum_k m_eff,k = (Psi R_b)^T M_{:,i} M_ii^{-1} M_{i,:} (Psi R_b):
   the mass of the fixed-interface problem; M_res is then the part of M_rr on the interface DOF.

   Every method (orthonormalized final basis, or a raw basis of eigenvectors): with R_cm the
   geometric rigid motions about the centre of mass, L = Phi^T M R_cm, m_eff,k = L_k^T L_k / m_k,
   which sums to R_cm^T M R_cm when the basis spans the rigid motions (a free part: the rigid
   modes carry all of it); for a supported part (fixed DOF) this is the classical base-excitation
   effective mass. */
#include "flexcms/private/bodyimpl.h"

const char *const CmsEquilibrationNames[] = {"none", "reactions", "inertia_relief"};

static const char *const dir_names[6] = {"x", "y", "z", "rx", "ry", "rz"};

static inline void Cross(const PetscReal a[3], const PetscReal b[3], PetscReal c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

PetscErrorCode CmsBodyParticipationSetFromOptions(CmsBody body)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(body->comm, NULL, "flexcms effective mass and interface compliance", NULL);
  PetscCall(PetscOptionsReal("-cms_mass_fraction_warn", "Warn when the retained modes of a supported model (cb: fixed interface; fixed DOF) carry less than this fraction of the rigid mass in a translational direction", NULL, body->mass_warn, &body->mass_warn, NULL));
  PetscCall(PetscOptionsReal("-cms_flexibility_warn", "Warn when the enabled modes keep less than this fraction of the static interface compliance of a load pattern (measured when a non-rigid mode is disabled)", NULL, body->flex_warn, &body->flex_warn, NULL));
  PetscOptionsEnd();
  PetscCheck(body->mass_warn >= 0 && body->mass_warn <= 1, body->comm, PETSC_ERR_USER_INPUT, "-cms_mass_fraction_warn %g: give a fraction in [0, 1]", (double)body->mass_warn);
  PetscCheck(body->flex_warn >= 0 && body->flex_warn <= 1, body->comm, PETSC_ERR_USER_INPUT, "-cms_flexibility_warn %g: give a fraction in [0, 1]", (double)body->flex_warn);
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyParticipationReset(CmsBody body)
{
  PetscReal mw = body->mass_warn, fw = body->flex_warn;

  PetscFunctionBeginUser;
  PetscCall(PetscFree3(body->q_freq, body->q_L, body->q_eff));
  PetscCall(PetscFree2(body->f_L, body->f_eff));
  PetscCall(PetscFree4(body->fl_node, body->fl_comp, body->fl_attach, body->fl_equil));
  PetscCall(PetscFree3(body->fl_all, body->fl_en, body->fl_frac));
  PetscCall(PetscMemzero(&body->em, sizeof(body->em)));
  PetscCall(PetscMemzero(&body->fl, sizeof(body->fl)));
  body->em.warn = mw;
  body->fl.warn = fw;
  PetscFunctionReturn(0);
}

/* The boundary DOF in the equation order (the order of the constraint-mode columns), their
   nodes and the rows of the final modes there, replicated; the reference point is the centroid
   of the interface nodes. */
PetscErrorCode CmsBodyBoundaryGet(const CmsBodyModel *bm, const CmsReductionModes *modes, CmsBodyBoundary *b)
{
  const CmsModelEquations *eqs = &bm->eqs;
  const CmsModelNodes     *nd  = &bm->nodes;
  PetscInt                 nb = eqs->nboundary_global, nf = modes->nf, nloc = 0, bstart = 0, *bidx, ld;
  PetscReal                c[4] = {0, 0, 0, 0};
  const PetscScalar       *p;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(b, sizeof(*b)));
  b->nb = nb;
  PetscCall(PetscMalloc1(eqs->n + 1, &bidx));
  for (PetscInt k = 0; k < eqs->n; k++) bidx[k] = eqs->boundary[k] ? nloc++ : -1;
  PetscCall(CmsExclusiveScan(bm->comm, nloc, &bstart));
  PetscCall(PetscCalloc3(PetscMax(nb, 1), &b->node_id, PetscMax(nb, 1), &b->comp, PetscMax(nb, 1), &b->attach));
  PetscCall(PetscCalloc2(3 * PetscMax(nb, 1), &b->x, PetscMax(nb * nf, 1), &b->Phib));
  PetscCall(MatDenseGetLDA(modes->Phi, &ld));
  PetscCall(MatDenseGetArrayRead(modes->Phi, &p));
  for (PetscInt a = 0; a < nd->n; a++) {
    PetscBool on = PETSC_FALSE;
    for (PetscInt cc = 0; cc < nd->ncomp[a]; cc++) {
      PetscInt eq = nd->eq[a * CMS_MAX_COMP + cc], k, j;
      if (eq < 0 || !eqs->boundary[eq - eqs->start]) continue;
      k             = eq - eqs->start;
      j             = bstart + bidx[k];
      on            = PETSC_TRUE;
      b->node_id[j] = nd->id[a];
      b->comp[j]    = cc;
      b->attach[j]  = nd->attach[a] + 1; /* summed over the ranks: -1 stored as 0 */
      for (PetscInt d = 0; d < 3; d++) b->x[3 * j + d] = nd->x[3 * a + d];
      for (PetscInt m = 0; m < nf; m++) b->Phib[j * nf + m] = PetscRealPart(p[k + m * ld]);
    }
    if (on) {
      for (PetscInt d = 0; d < 3; d++) c[d] += nd->x[3 * a + d];
      c[3] += 1;
    }
  }
  PetscCall(MatDenseRestoreArrayRead(modes->Phi, &p));
  PetscCall(PetscFree(bidx));
  if (nb) {
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, b->node_id, (PetscMPIInt)nb, MPIU_INT, MPI_SUM, bm->comm));
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, b->comp, (PetscMPIInt)nb, MPIU_INT, MPI_SUM, bm->comm));
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, b->attach, (PetscMPIInt)nb, MPIU_INT, MPI_SUM, bm->comm));
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, b->x, (PetscMPIInt)(3 * nb), MPIU_REAL, MPIU_SUM, bm->comm));
    if (nf) PetscCall(MPIU_Allreduce(MPI_IN_PLACE, b->Phib, (PetscMPIInt)(nb * nf), MPIU_REAL, MPIU_SUM, bm->comm));
  }
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, c, 4, MPIU_REAL, MPIU_SUM, bm->comm));
  for (PetscInt j = 0; j < nb; j++) b->attach[j] -= 1;
  for (PetscInt d = 0; d < 3; d++) b->ref[d] = c[3] > 0 ? c[d] / c[3] : 0;
  PetscFunctionReturn(0);
}

/* R_b (nb x 6, row-major): the rigid motion u = t + theta x (x - p) at every boundary DOF. */
PetscErrorCode CmsBodyBoundaryRigid(const CmsBodyBoundary *b, const PetscReal p[3], PetscReal Rb[])
{
  PetscFunctionBeginUser;
  for (PetscInt j = 0; j < b->nb; j++) {
    PetscReal       *row = &Rb[6 * j];
    const PetscReal  r[3] = {b->x[3 * j] - p[0], b->x[3 * j + 1] - p[1], b->x[3 * j + 2] - p[2]};
    PetscInt         c    = b->comp[j];
    for (PetscInt d = 0; d < 6; d++) row[d] = 0;
    row[c] = 1;
    if (c < 3)
      for (PetscInt d = 0; d < 3; d++) {
        const PetscReal e[3] = {d == 0, d == 1, d == 2};
        PetscReal       w[3];
        Cross(e, r, w);
        row[3 + d] = w[c];
      }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyBoundaryDestroy(CmsBodyBoundary *b)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree3(b->node_id, b->comp, b->attach));
  PetscCall(PetscFree2(b->x, b->Phib));
  PetscFunctionReturn(0);
}

#define CMS_RITZ_DEPENDENT_TOL 1e-10 /* directions of the scaled Mhat_qq below this share of its largest eigenvalue are dependent */

/* The fixed-boundary modes as Ritz vectors of their own span: Z (nq x *nz, column-major) with
   Z^T Mhat_qq Z = I and Z^T Khat_qq Z = diag(lam), from the scaled Mhat_qq (dependent directions
   dropped, as in the orthonormalization) and the eigenvectors of W^T Khat_qq W. For converged
   eigenvectors these are the modes themselves at unit modal mass; unlike the vectors as
   delivered, they are M-orthogonal also within a repeated eigenvalue, so that the effective
   masses add up. */
static PetscErrorCode RitzModes(MPI_Comm comm, PetscInt nq, const PetscReal Mqq[], const PetscReal Kqq[], PetscReal Z[], PetscReal lam[], PetscInt *nz)
{
  PetscReal *d, *Ms, *s, *W, *KW, *Kw, smax = 0;
  PetscInt   n = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc6(nq, &d, nq * nq, &Ms, nq, &s, nq * nq, &W, nq * nq, &KW, nq * nq, &Kw));
  for (PetscInt i = 0; i < nq; i++) d[i] = Mqq[i + i * nq] > 0 ? 1.0 / PetscSqrtReal(Mqq[i + i * nq]) : 0.0;
  for (PetscInt j = 0; j < nq; j++)
    for (PetscInt i = 0; i < nq; i++) Ms[i + j * nq] = d[i] * Mqq[i + j * nq] * d[j];
  PetscCall(CmsDenseSymEig(nq, Ms, s));
  for (PetscInt j = 0; j < nq; j++) smax = PetscMax(smax, s[j]);
  for (PetscInt j = 0; j < nq; j++) {
    if (!(s[j] > CMS_RITZ_DEPENDENT_TOL * smax)) continue;
    for (PetscInt i = 0; i < nq; i++) W[i + n * nq] = d[i] * Ms[i + j * nq] / PetscSqrtReal(s[j]);
    n++;
  }
  if (n) {
    PetscCall(CmsGemmShared(comm, "N", nq, n, nq, Kqq, nq, W, nq, KW));
    PetscCall(CmsGemmShared(comm, "T", n, n, nq, W, nq, KW, nq, Kw));
    CmsDenseSymmetrize(n, Kw);
    PetscCall(CmsDenseSymEig(n, Kw, lam));
    PetscCall(CmsGemmShared(comm, "N", nq, n, n, W, nq, Kw, n, Z));
  }
  *nz = n;
  PetscCall(PetscFree6(d, Ms, s, W, KW, Kw));
  PetscFunctionReturn(0);
}

/* The fixed-interface table of a Craig-Bampton raw basis (constraint columns 0..nb-1 in the
   boundary equation order, then the fixed-boundary modes). */
static PetscErrorCode FixedInterface(CmsBody body, MPI_Comm comm, const CmsReductionRaw *raw, const CmsBodyBoundary *b)
{
  CmsBodyEffectiveMass *em = &body->em;
  PetscInt              nb = raw->nb, nr = raw->nr, nq = nr - nb, nz = 0;
  PetscReal            *Rb, *Mqq, *Kqq, *Z, *lam, *G;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(6 * nb, &Rb));
  PetscCall(CmsBodyBoundaryRigid(b, b->ref, Rb));
  for (PetscInt d = 0; d < 3; d++) em->ref[d] = b->ref[d];
  /* M_rr = R_b^T Mhat_bb R_b (Mhat column-major nr x nr) */
  for (PetscInt r = 0; r < 6; r++)
    for (PetscInt s = 0; s < 6; s++) {
      PetscReal v = 0;
      for (PetscInt i = 0; i < nb; i++)
        for (PetscInt j = 0; j < nb; j++) v += Rb[6 * i + r] * raw->Mhat[i + j * nr] * Rb[6 * j + s];
      em->q_Mrr[6 * r + s] = v;
    }
  PetscCall(PetscArraycpy(em->q_resid, em->q_Mrr, 36));
  PetscCall(PetscMalloc5(PetscMax(nq * nq, 1), &Mqq, PetscMax(nq * nq, 1), &Kqq, PetscMax(nq * nq, 1), &Z, PetscMax(nq, 1), &lam, 6 * PetscMax(nq, 1), &G));
  for (PetscInt j = 0; j < nq; j++)
    for (PetscInt i = 0; i < nq; i++) {
      Mqq[i + j * nq] = raw->Mhat[(nb + i) + (nb + j) * nr];
      Kqq[i + j * nq] = raw->Khat[(nb + i) + (nb + j) * nr];
    }
  for (PetscInt k = 0; k < nq; k++) /* G = Mhat_qb R_b, column-major nq x 6 */
    for (PetscInt d = 0; d < 6; d++) {
      PetscReal v = 0;
      for (PetscInt j = 0; j < nb; j++) v += raw->Mhat[(nb + k) + j * nr] * Rb[6 * j + d];
      G[k + d * nq] = v;
    }
  if (nq) PetscCall(RitzModes(comm, nq, Mqq, Kqq, Z, lam, &nz));
  PetscCall(PetscMalloc3(PetscMax(nz, 1), &body->q_freq, 6 * PetscMax(nz, 1), &body->q_L, 6 * PetscMax(nz, 1), &body->q_eff));
  for (PetscInt k = 0; k < nz; k++) {
    PetscReal *L = &body->q_L[6 * k];
    body->q_freq[k] = PetscSqrtReal(PetscMax(lam[k], 0.0)) / (2 * PETSC_PI);
    for (PetscInt d = 0; d < 6; d++) { /* L = Z^T Mhat_qb R_b, unit modal mass */
      L[d] = 0;
      for (PetscInt i = 0; i < nq; i++) L[d] += Z[i + k * nq] * G[i + d * nq];
      body->q_eff[6 * k + d] = L[d] * L[d];
    }
    for (PetscInt r = 0; r < 6; r++)
      for (PetscInt s = 0; s < 6; s++) em->q_resid[6 * r + s] -= L[r] * L[s];
  }
  PetscCall(PetscFree5(Mqq, Kqq, Z, lam, G));
  PetscCall(PetscFree(Rb));
  em->fixed  = PETSC_TRUE;
  em->nq     = nz;
  em->q_freq = body->q_freq;
  em->q_L    = body->q_L;
  em->q_eff  = body->q_eff;
  PetscFunctionReturn(0);
}

/* The final-basis table about the centre of mass. The geometric motions R (about the node
   centroid c) give A = R^T M R, whose translation-rotation block is m (e_j x r)_i with r the
   offset of the centre of mass from c; R_cm = R S with S = I except S(t_i, w_j) = -(e_j x r)_i. */
static PetscErrorCode FinalBasis(CmsBody body, const CmsBodyModel *bm, const CmsReductionModes *modes)
{
  CmsBodyEffectiveMass *em = &body->em;
  PetscInt              nf = modes->nf;
  Mat                   R, MR;
  PetscReal             A[36], S[36], AS[36], *G, m, r[3], c[3] = {0, 0, 0};

  PetscFunctionBeginUser;
  PetscCall(CmsModelGetRigidBodyModes(bm->model, &R));
  if (!R) {
    PetscCall(PetscStrncpy(em->note, "no node positions: no rigid-body motions to project on", sizeof(em->note)));
    PetscFunctionReturn(0);
  }
  PetscCall(CmsMatMatMult(bm->M, R, MAT_INITIAL_MATRIX, &MR));
  PetscCall(CmsDenseLocalGram(R, MR, A)); /* column-major, symmetric */
  PetscCall(PetscMalloc1(6 * PetscMax(nf, 1), &G));
  if (nf) PetscCall(CmsDenseLocalGram(modes->Phi, MR, G)); /* G[k + d nf] = phi_k^T M R_d */
  PetscCall(MatDestroy(&MR));
  PetscCall(MatDestroy(&R));
  m = A[0];
  if (!(m > 0)) {
    PetscCall(PetscFree(G));
    PetscCall(PetscStrncpy(em->note, "no translational mass on the free DOF", sizeof(em->note)));
    PetscFunctionReturn(0);
  }
  r[2] = A[0 + 4 * 6] / m;
  r[0] = A[1 + 5 * 6] / m;
  r[1] = A[2 + 3 * 6] / m;
  for (PetscInt i = 0; i < 36; i++) S[i] = (i % 7 == 0) ? 1 : 0; /* column-major identity */
  for (PetscInt j = 0; j < 3; j++) {
    const PetscReal e[3] = {j == 0, j == 1, j == 2};
    PetscReal       w[3];
    Cross(e, r, w);
    for (PetscInt i = 0; i < 3; i++) S[i + (3 + j) * 6] = -w[i];
  }
  PetscCall(CmsGemm("N", 6, 6, 6, A, 6, S, 6, AS, 6));
  PetscCall(CmsGemm("T", 6, 6, 6, S, 6, AS, 6, A, 6)); /* A <- S^T A S */
  for (PetscInt i = 0; i < 6; i++)
    for (PetscInt j = 0; j < 6; j++) em->f_Mrr[6 * i + j] = A[i + 6 * j];
  for (PetscInt a = 0; a < bm->nodes.n; a++)
    for (PetscInt d = 0; d < 3; d++) c[d] += bm->nodes.x[3 * a + d];
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, c, 3, MPIU_REAL, MPIU_SUM, bm->comm));
  for (PetscInt d = 0; d < 3; d++) em->cm[d] = c[d] / bm->nodes.nglobal + r[d];
  PetscCall(PetscMalloc2(6 * PetscMax(nf, 1), &body->f_L, 6 * PetscMax(nf, 1), &body->f_eff));
  for (PetscInt k = 0; k < nf; k++) {
    PetscReal mk = modes->gen_mass[k];
    for (PetscInt d = 0; d < 6; d++) {
      PetscReal v = 0;
      for (PetscInt i = 0; i < 6; i++) v += G[k + i * nf] * S[i + d * 6];
      body->f_L[6 * k + d]   = v;
      body->f_eff[6 * k + d] = mk > 0 ? v * v / mk : 0;
    }
  }
  PetscCall(PetscFree(G));
  em->final = PETSC_TRUE;
  em->nf    = nf;
  em->f_L   = body->f_L;
  em->f_eff = body->f_eff;
  PetscFunctionReturn(0);
}

/* The share of the rigid mass per direction and the warning of a supported model. */
static PetscErrorCode Fractions(CmsBody body, const CmsBodyModel *bm)
{
  CmsBodyEffectiveMass *em = &body->em;
  const PetscReal      *eff = em->fixed ? em->q_eff : em->f_eff, *Mrr = em->fixed ? em->q_Mrr : em->f_Mrr;
  PetscInt              n   = em->fixed ? em->nq : em->nf;
  char                  low[128] = "";

  PetscFunctionBeginUser;
  for (PetscInt d = 0; d < 6; d++) em->fraction[d] = -1;
  if (!em->fixed && !em->final) PetscFunctionReturn(0);
  em->supported = (PetscBool)(em->fixed || bm->eqs.nfixed_global > 0);
  for (PetscInt d = 0; d < 6; d++) {
    PetscReal s = 0, ref = Mrr[6 * d + d];
    if (!(ref > 1e-12 * PetscMax(Mrr[0], Mrr[7]))) continue; /* no mass in this direction */
    for (PetscInt k = 0; k < n; k++) s += eff[6 * k + d];
    em->fraction[d] = s / ref;
    if (d < 3 && em->supported && em->fraction[d] < em->warn) {
      char b[32];
      PetscCall(PetscSNPrintf(b, sizeof(b), "%s%s %.1f%%", low[0] ? ", " : "", dir_names[d], (double)(100 * em->fraction[d])));
      PetscCall(PetscStrlcat(low, b, sizeof(low)));
    }
  }
  if (low[0]) PetscCall(PetscFPrintf(bm->comm, PETSC_STDERR, "flexcms: WARNING: the retained %s modes carry only %s of the rigid mass (below -cms_mass_fraction_warn %g): the reduced model misses inertia the part has under %s excitation; compute more modes (-cms_nmodes, -cms_fmax)\n", em->fixed ? "fixed-boundary" : "normal", low, (double)em->warn, em->fixed ? "interface" : "base"));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyComputeParticipation(CmsBody body, CmsModel model, CmsReduction red)
{
  CmsBodyModel      bm;
  CmsReductionModes modes;
  CmsReductionRaw   raw;
  CmsBodyBoundary   b;
  PetscBool         coupled = PETSC_FALSE, cb = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(CmsBodyParticipationReset(body));
  PetscCall(CmsBodyModelGet(model, &bm));
  PetscCall(CmsReductionGetModes(red, &modes));
  PetscCall(CmsReductionGetRaw(red, &raw));
  PetscCall(CmsBodyBoundaryGet(&bm, &modes, &b));
  for (PetscInt j = 0; j < raw.nr; j++) coupled = (PetscBool)(coupled || raw.kind[j] == CMS_RAW_CONSTRAINT || raw.kind[j] == CMS_RAW_ATTACHMENT);
  cb = (PetscBool)(raw.nb > 0 && raw.nb == b.nb);
  for (PetscInt j = 0; cb && j < raw.nr; j++) cb = (PetscBool)((j < raw.nb) == (raw.kind[j] == CMS_RAW_CONSTRAINT) && (j < raw.nb || raw.kind[j] == CMS_RAW_NORMAL));
  if (cb && bm.info.coordinates) PetscCall(FixedInterface(body, bm.comm, &raw, &b));
  else if (cb) PetscCall(PetscStrncpy(body->em.note, "no node positions: no rigid motion of the interface", sizeof(body->em.note)));
  if (modes.orthonormalized || !coupled) PetscCall(FinalBasis(body, &bm, &modes));
  PetscCall(Fractions(body, &bm));
  PetscCall(CmsBodyComputeFlexibility(body, &bm, &modes, &b));
  PetscCall(CmsBodyBoundaryDestroy(&b));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyGetEffectiveMass(CmsBody body, CmsBodyEffectiveMass *em)
{
  PetscFunctionBeginUser;
  *em = body->em;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyGetFlexibility(CmsBody body, CmsBodyFlexibility *fl)
{
  PetscFunctionBeginUser;
  *fl = body->fl;
  PetscFunctionReturn(0);
}
