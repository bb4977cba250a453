/* Orthonormalization of the raw CMS basis (docs/theory/orthonormalization.md): the small dense generalized eigenproblem
   Khat q = lambda Mhat q turns the raw basis T into an equivalent Mhat-orthonormal basis
   Phi = T Q in which every mode has a natural frequency. Rigid-body modes are identified by a
   relative frequency tolerance and disabled; dependent directions of the raw basis (a
   numerically singular Mhat) are removed and reported, never left to produce spurious modes. */
#include "flexcms/private/reduceimpl.h"
#include <petscblaslapack.h>

static PetscErrorCode AllocFinal(CmsReduction red, PetscInt nf)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree4(red->lambda, red->gen_mass, red->gen_stiff, red->residual));
  PetscCall(PetscFree4(red->kind, red->enabled, red->frequency, red->origin));
  PetscCall(PetscMalloc4(nf, &red->lambda, nf, &red->gen_mass, nf, &red->gen_stiff, nf, &red->residual));
  PetscCall(PetscMalloc4(nf, &red->kind, nf, &red->enabled, nf, &red->frequency, nf, &red->origin));
  red->nf = nf;
  for (PetscInt j = 0; j < nf; j++) red->residual[j] = -1;
  PetscFunctionReturn(0);
}

/* Round-off floor of the reduced eigenproblem, in units of machine epsilon times its largest
   eigenvalue: the computed eigenvalues of exact zero modes (rigid-body motions) spread over
   about u lambda_max (Khat = T^T K T carries the rounding of the stiffest terms of K), measured 0.1
   to 3 u lambda_max; an eigenvalue below the floor cannot be told from zero in double precision. */
#define CMS_ZERO_FLOOR 1e2

/* The largest eigenvalue a mode classified rigid may have (docs/user/output.md#modeskind):
     max(r^2 lambda_ref, CMS_ZERO_FLOOR u lambda_max, 1e-6 |sigma|),
   r = -cms_rigid_tol, lambda_ref the highest retained normal-mode eigenvalue (the fixed-interface
   modes of cb, the free ones of cc; modal and a basis without normal modes: lambda_max).
   lambda_max itself is no reference for a CMS basis: its boundary eigenvectors carry the stiffest
   frequencies of the part (the steel of a steel-aluminium part, the thickness of a thin plate),
   and r^2 lambda_max can exceed the first elastic eigenvalue of a soft or slender part. */
static PetscReal RigidThreshold(CmsReduction red, PetscReal lmax)
{
  PetscReal lref = 0;

  if (red->nb > 0)
    for (PetscInt j = 0; j < red->nr; j++)
      if (red->raw_kind[j] == CMS_RAW_NORMAL) lref = PetscMax(lref, red->raw_lambda[j]);
  if (!(lref > 0)) lref = lmax;
  return PetscMax(PetscMax(red->rigid_tol * red->rigid_tol * lref, CMS_ZERO_FLOOR * PETSC_MACHINE_EPSILON * lmax), 1e-6 * PetscAbsReal(red->shift));
}

/* The one rule for the frequency of a final mode (docs/user/output.md): a mode classified rigid
   has frequency exactly 0, whatever round-off its computed eigenvalue carries (it stays in
   red->lambda, /modes/eigenvalue); every other mode f = sqrt(max(lambda, 0)) / (2 pi). Every
   consumer (file, summary, XDMF names, exports, the band of -cms_fmin) reads red->frequency. */
static void SetFrequencies(CmsReduction red)
{
  for (PetscInt j = 0; j < red->nf; j++) red->frequency[j] = red->kind[j] == CMS_MODE_RIGID ? 0.0 : PetscSqrtReal(PetscMax(red->lambda[j], 0.0)) / (2 * PETSC_PI);
}

/* The origin of each final mode phi_k = T q_k (/modes/origin): in the mass-normalized raw
   coordinates (column j of T scaled to unit generalized mass, its coordinate Q_jk sqrt(Mhat_jj))
   the weight of raw column j in mode k is w_jk = Mhat_jj Q_jk^2; the origin is the raw block
   (rigid, constraint, attachment, normal: /reduced/kind) with the largest sum of w_jk over its
   columns, the first block in that order on a tie. Q is replicated: every rank computes the same.
   Without orthonormalization Q = I: the origin is the raw kind of the column itself. */
static void SetOrigins(CmsReduction red)
{
  static const CmsRawKind order[] = {CMS_RAW_RIGID, CMS_RAW_CONSTRAINT, CMS_RAW_ATTACHMENT, CMS_RAW_NORMAL};
  PetscInt                nr      = red->nr;

  for (PetscInt k = 0; k < red->nf; k++) {
    PetscReal share[CMS_RAW_NKINDS] = {0}, best = -1;
    for (PetscInt j = 0; j < nr; j++) share[red->raw_kind[j]] += red->Mhat[j + j * nr] * PetscSqr(red->Q[j + k * nr]);
    for (size_t b = 0; b < sizeof(order) / sizeof(order[0]); b++)
      if (share[order[b]] > best) {
        best           = share[order[b]];
        red->origin[k] = order[b];
      }
  }
}

/* More zero-frequency modes than -cms_max_rigid: a mechanism, unless the threshold is at the
   rounding level, in which case the lowest elastic modes may be below what double precision
   resolves: the round-off floor of the reduced model (its largest eigenvalue lambda_max) or that
   of K itself (100 u max_j K_jj/M_jj, which the shift term 1e-6 |sigma| of a shifted problem
   stays below). */
static PetscErrorCode MechanismError(CmsReduction red, PetscReal rtol2, PetscReal lmax)
{
  MPI_Comm  comm = PetscObjectComm((PetscObject)red);
  PetscReal dmax, scale, floor;

  PetscFunctionBeginUser;
  PetscCall(CmsReductionDiagonalRatioMax(red, &dmax));
  scale = PetscMax(lmax, dmax);
  floor = CMS_ZERO_FLOOR * PETSC_MACHINE_EPSILON * scale;
  if (rtol2 <= floor)
    SETERRQ(comm, PETSC_ERR_USER_INPUT, "the model has %" PetscInt_FMT " zero-frequency modes, more than %" PetscInt_FMT ", all with eigenvalues below %g (rad/s)^2 (%g Hz), at the rounding level 100 u lambda_max of the model (lambda_max >= %g): a mechanism (parts joined by a node or an edge, or loose elements), or a part so thin or slender, or of so high a stiffness contrast, that double precision cannot tell its lowest elastic modes from rigid motion%s; fix the mesh, or declare the count with -cms_max_rigid (docs/user/limitations.md)", red->nrigid, red->max_rigid, (double)rtol2, (double)(PetscSqrtReal(rtol2) / (2 * PETSC_PI)), (double)scale, lmax >= dmax && red->nb > 0 ? " (the constraint or attachment modes carry the stiffest frequencies of the part: fewer interface DOF, or a modal reduction, lower lambda_max)" : "");
  SETERRQ(comm, PETSC_ERR_USER_INPUT, "the model has %" PetscInt_FMT " zero-frequency modes, more than %" PetscInt_FMT ": a mechanism (parts joined by a node or an edge, or loose elements); fix the mesh or declare the count with -cms_max_rigid", red->nrigid, red->max_rigid);
}

/* The zero-frequency eigenspace has no preferred basis: the small dense eigensolver returns any
   rotation of it, which changes with round-off (rank count, MUMPS scheduling). Rotate the rigid
   modes to the canonical basis: Gram-Schmidt of the projections of the geometric motions
   (x, y, z translations, then rotations; with translations present the rotations come out about
   the centre of mass) onto the rigid subspace, then any remaining directions (mechanisms).
   Phi_r <- Phi_r U, Q_r <- Q_r U, U orthogonal (the modes stay M-orthonormal). */
static PetscErrorCode CanonicalRigidBasis(CmsReduction red)
{
  PetscInt   nz = red->nrigid, nr = red->nr, k = 0, nc = 0;
  PetscReal *C, *U, *tmp, Grr[36];
  Mat        MR = NULL, Pr;

  PetscFunctionBeginUser;
  if (nz < 1 || !red->R) PetscFunctionReturn(0);
  PetscCall(MatGetSize(red->R, NULL, &nc));
  PetscCall(PetscCalloc3(nz * (nc + nz), &C, nz * nz, &U, nr * nz, &tmp));
  PetscCall(CmsMatMatMult(red->M, red->R, MAT_INITIAL_MATRIX, &MR));
  PetscCall(MatDenseGetSubMatrix(red->Phi, PETSC_DECIDE, PETSC_DECIDE, 0, nz, &Pr));
  PetscCall(CmsDenseLocalGram(Pr, MR, C)); /* C (nz x nc) = Phi_r^T M R: the projections */
  PetscCall(CmsDenseLocalGram(red->R, MR, Grr));
  for (PetscInt j = 0; j < nz; j++) C[j + (nc + j) * nz] = 1; /* then the unit directions */
  for (PetscInt j = 0; j < nc + nz && k < nz; j++) {
    /* a motion's projection is compared with its own M-norm, |C_j| <= ||R_j||_M: translations
       (unit entries) and rotations (entries of the part's size) alike, whatever the unit of length */
    PetscReal *c = &C[j * nz], nrm = 0, ref = j < nc ? PetscSqrtReal(PetscMax(Grr[j + j * nc], 0.0)) : 1;
    for (PetscInt pass = 0; pass < 2; pass++)
      for (PetscInt l = 0; l < k; l++) {
        PetscReal d = 0;
        for (PetscInt i = 0; i < nz; i++) d += U[i + l * nz] * c[i];
        for (PetscInt i = 0; i < nz; i++) c[i] -= d * U[i + l * nz];
      }
    for (PetscInt i = 0; i < nz; i++) nrm += c[i] * c[i];
    nrm = PetscSqrtReal(nrm);
    if (!(nrm > 1e-6 * ref)) continue; /* this motion is not (or no longer) in the rigid subspace */
    for (PetscInt i = 0; i < nz; i++) U[i + k * nz] = c[i] / nrm;
    k++;
  }
  PetscCheck(k == nz, PetscObjectComm((PetscObject)red), PETSC_ERR_PLIB, "rigid basis: %" PetscInt_FMT " of %" PetscInt_FMT " directions", k, nz);
  PetscCall(CmsDenseAddProduct(Pr, 0.0, 1.0, Pr, U));
  PetscCall(MatDenseRestoreSubMatrix(red->Phi, &Pr));
  PetscCall(CmsGemm("N", nr, nz, nz, red->Q, nr, U, nz, tmp, nr));
  PetscCall(PetscArraycpy(red->Q, tmp, nr * nz));
  /* lambda and the generalized stiffness of the rigid modes keep their sorted round-off values:
     the rotation mixes values that are all zero to the same accuracy */
  PetscCall(MatDestroy(&MR));
  PetscCall(PetscFree3(C, U, tmp));
  PetscFunctionReturn(0);
}

/* Dependent directions removed: every rigid-body motion the raw basis spans must survive in the
   final basis, or the model loses rigid modes and gains spurious elastic ones (a tolerance
   -cms_dependent_tol that removes independent directions). With Phi_r the M-orthonormal rigid
   modes of the part (the geometric motions K annihilates) and G = T^T M Phi_r:
     in span(T):   P_T   = G^T Mhat^+ G         (Mhat^+ from the scaled eigen-decomposition, at
                                                 round-off level, not at the removal tolerance)
     in span(Phi): P_Phi = (Q^T G)^T (Q^T G)    (Phi = T Q is M-orthonormal)
   are the M-projections' Gram matrices, eigenvalues in [0, 1]: a rigid motion in a span has
   eigenvalue 1. n_T = #{eig(P_T) >= 1 - 1e-6} motions are spanned by T; the deficit
   sum of (1 - eig) over the n_T largest eigenvalues of P_Phi is what the removal took away. A
   deficit above 1e-6, or fewer modes classified rigid than n_T, is an error naming the numbers. */
static PetscErrorCode CheckRigidKept(CmsReduction red, char fail[], size_t len)
{
  Mat        Phir = NULL, MP;
  PetscInt   nr = red->nr, nf = red->nf, nrig = 0, nT = 0, k = 0;
  PetscReal *G, *H, *QG, *PT, *PP, *lt, *lp, *d, *Ms, *s, smax = 0, deficit = 0;

  PetscFunctionBeginUser;
  if (!red->ndependent || !red->R) PetscFunctionReturn(0);
  PetscCall(CmsReductionRigidModes(red, 1e-8, &Phir, &nrig));
  if (!nrig) PetscFunctionReturn(0);
  PetscCall(PetscMalloc6(nr * nrig, &G, nr * nrig, &H, nf * nrig, &QG, nrig * nrig, &PT, nrig * nrig, &PP, 2 * nrig, &lt));
  PetscCall(PetscMalloc3(nr, &d, nr * nr, &Ms, nr, &s));
  lp = lt + nrig;
  PetscCall(CmsMatMatMult(red->M, Phir, MAT_INITIAL_MATRIX, &MP));
  PetscCall(CmsDenseLocalGram(red->T, MP, G)); /* nr x nrig */
  PetscCall(MatDestroy(&MP));
  PetscCall(MatDestroy(&Phir));
  /* H = S^{-1/2} U^T D G over the directions above round-off: P_T = H^T H */
  for (PetscInt i = 0; i < nr; i++) d[i] = red->Mhat[i + i * nr] > 0 ? 1.0 / PetscSqrtReal(red->Mhat[i + i * nr]) : 0.0;
  for (PetscInt j = 0; j < nr; j++)
    for (PetscInt i = 0; i < nr; i++) Ms[i + j * nr] = d[i] * red->Mhat[i + j * nr] * d[j];
  PetscCall(CmsDenseSymEig(nr, Ms, s));
  for (PetscInt i = 0; i < nr; i++) smax = PetscMax(smax, s[i]);
  for (PetscInt j = 0; j < nr; j++) {
    if (!(s[j] > 1e-13 * smax)) continue;
    for (PetscInt c = 0; c < nrig; c++) {
      PetscReal v = 0;
      for (PetscInt i = 0; i < nr; i++) v += Ms[i + j * nr] * d[i] * G[i + c * nr];
      H[k + c * nr] = v / PetscSqrtReal(s[j]);
    }
    k++;
  }
  PetscCall(CmsGemm("T", nrig, nrig, k, H, nr, H, nr, PT, nrig));
  PetscCall(CmsGemm("T", nf, nrig, nr, red->Q, nr, G, nr, QG, nf));
  PetscCall(CmsGemm("T", nrig, nrig, nf, QG, nf, QG, nf, PP, nrig));
  CmsDenseSymmetrize(nrig, PT);
  CmsDenseSymmetrize(nrig, PP);
  PetscCall(CmsDenseSymEig(nrig, PT, lt));
  PetscCall(CmsDenseSymEig(nrig, PP, lp));
  for (PetscInt j = 0; j < nrig; j++) nT += lt[j] >= 1 - 1e-6;
  for (PetscInt j = nrig - nT; j < nrig; j++) deficit += PetscMax(1 - lp[j], 0.0); /* ascending: the nT largest */
  PetscCall(PetscFree3(d, Ms, s));
  PetscCall(PetscFree6(G, H, QG, PT, PP, lt));
  PetscCall(PetscInfo(NULL, "orthonormalization: the raw basis spans %" PetscInt_FMT " of the part's %" PetscInt_FMT " rigid-body modes; after the removal their M-projection deficit is %g, %" PetscInt_FMT " modes classified rigid\n", nT, nrig, (double)deficit, red->nrigid));
  if (!(deficit <= 1e-6 && red->nrigid >= nT)) PetscCall(PetscSNPrintf(fail, len, "orthonormalization: removing %" PetscInt_FMT " direction(s) of the raw basis as dependent (reduced mass singular to -cms_dependent_tol %g) took rigid-body motion away: the raw basis spans %" PetscInt_FMT " rigid-body motion(s), the final basis reproduces them to an M-norm deficit of %.3g (sum over the motions of 1 - |projection|^2) and has %" PetscInt_FMT " rigid mode(s) instead of %" PetscInt_FMT "; the removed directions were not dependent: lower -cms_dependent_tol (default 1e-10)", red->ndependent, (double)red->dependent_tol, nT, (double)deficit, red->nrigid, nT));
  PetscFunctionReturn(0);
}

/* The independent directions of the raw basis in the reduced mass: with the diagonal scaling
   D = diag(Mhat)^{-1/2} (a unit diagonal keeps the decomposition accurate when constraint and
   normal modes have very different generalized masses), D Mhat D = U S U^T (Ms <- U, s <- S,
   *smax = max S), and W = D U_k S_k^{-1/2} over the *nf eigenvalues above -cms_dependent_tol
   times *smax: W^T Mhat W = I. d, Ms, W: nr, nr x nr, nr x nr (column-major). */
static PetscErrorCode IndependentDirections(CmsReduction red, PetscReal d[], PetscReal Ms[], PetscReal s[], PetscReal W[], PetscReal *smax, PetscInt *nf)
{
  PetscInt nr = red->nr;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < nr; i++) {
    PetscReal mii = red->Mhat[i + i * nr];
    d[i]          = mii > 0 ? 1.0 / PetscSqrtReal(mii) : 0.0;
  }
  for (PetscInt j = 0; j < nr; j++)
    for (PetscInt i = 0; i < nr; i++) Ms[i + j * nr] = d[i] * red->Mhat[i + j * nr] * d[j];
  PetscCall(CmsDenseSymEig(nr, Ms, s));
  *smax = 0;
  for (PetscInt i = 0; i < nr; i++) *smax = PetscMax(*smax, s[i]);
  *nf = 0;
  for (PetscInt j = 0; j < nr; j++) {
    if (!(s[j] > red->dependent_tol * *smax)) continue;
    for (PetscInt i = 0; i < nr; i++) W[i + *nf * nr] = d[i] * Ms[i + j * nr] / PetscSqrtReal(s[j]);
    (*nf)++;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode OrthonormalizeOnce(CmsReduction red, char fail[], size_t len)
{
  PetscInt           nr = red->nr, nf = 0, m, ldt;
  PetscReal         *d, *Ms, *s, *W, *KW, *Kw, *lam, smax = 0, lmax = 0, lcut = 0, rtol2, *flip, cond;
  const PetscScalar *t;
  PetscScalar       *phi;

  PetscFunctionBeginUser;
  PetscCheck(nr > 0, PetscObjectComm((PetscObject)red), PETSC_ERR_USER_INPUT, "the raw basis is empty: nothing to orthonormalize");
  PetscCall(PetscMalloc6(nr, &d, nr * nr, &Ms, nr, &s, nr * nr, &W, nr * nr, &KW, nr, &lam));
  PetscCall(IndependentDirections(red, d, Ms, s, W, &smax, &nf));
  red->ndependent = nr - nf;
  if (red->ndependent) PetscCall(CmsProgress(PetscObjectComm((PetscObject)red), "orthonormalization: %" PetscInt_FMT " dependent direction(s) of the raw basis removed (reduced mass singular to %g)", red->ndependent, (double)red->dependent_tol));
  PetscCheck(nf > 0, PetscObjectComm((PetscObject)red), PETSC_ERR_NOT_CONVERGED, "orthonormalization: the reduced mass matrix is zero");
  {
    PetscReal smin = smax;
    for (PetscInt j = 0; j < nr; j++)
      if (s[j] > red->dependent_tol * smax) smin = PetscMin(smin, s[j]);
    cond = smax / smin;
  }
  PetscCall(PetscInfo(NULL, "orthonormalization: condition number of the scaled reduced mass %g (%s)\n", (double)cond, cond <= red->ortho_cond ? "reduced-level" : "two passes at the full level"));
  PetscCall(MatGetLocalSize(red->T, &m, NULL));
  if (cond <= red->ortho_cond) {
    /* well-conditioned reduced mass: Q = W Z from the eigenvectors Z of W^T Khat W is
       M-orthonormal to about u cond(Mhat); Phi = T Q */
    PetscCall(CmsGemmShared(PetscObjectComm((PetscObject)red), "N", nr, nf, nr, red->Khat, nr, W, nr, KW));
    PetscCall(PetscMalloc1(nf * nf, &Kw));
    PetscCall(CmsGemmShared(PetscObjectComm((PetscObject)red), "T", nf, nf, nr, W, nr, KW, nr, Kw));
    CmsDenseSymmetrize(nf, Kw);
    PetscCall(CmsDenseSymEig(nf, Kw, lam));
    PetscCall(PetscFree(red->Q));
    PetscCall(PetscMalloc1(nr * nf, &red->Q));
    PetscCall(CmsGemmShared(PetscObjectComm((PetscObject)red), "N", nr, nf, nf, W, nr, Kw, nf, red->Q));
    PetscCall(MatDestroy(&red->Phi));
    PetscCall(MatCreateDense(PetscObjectComm((PetscObject)red), m, PETSC_DECIDE, PETSC_DETERMINE, nf, NULL, &red->Phi));
    PetscCall(PetscObjectSetName((PetscObject)red->Phi, "modes"));
    PetscCall(MatDenseGetLDA(red->T, &ldt));
    PetscCall(MatDenseGetArrayRead(red->T, &t));
    PetscCall(MatDenseGetArrayWrite(red->Phi, &phi));
    PetscCall(CmsGemm("N", m, nf, nr, t, ldt, red->Q, nr, phi, m));
    PetscCall(MatDenseRestoreArrayWrite(red->Phi, &phi));
    PetscCall(MatDenseRestoreArrayRead(red->T, &t));
    PetscCall(MatAssemblyBegin(red->Phi, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(red->Phi, MAT_FINAL_ASSEMBLY));
  } else {
  /* Two passes at the full level ("twice is enough"): Phi1 = T W is M-orthonormal only to
     u cond(Mhat), but G = Phi1^T M Phi1 measured on the full vectors is accurate, so
     Phi2 = Phi1 G^{-1/2} is M-orthonormal to round-off. The Rayleigh-Ritz step on
     Phi2^T K Phi2 then gives the eigenvectors Z: Phi = Phi2 Z, Q = W G^{-1/2} Z. */
  {
    Mat        Phi1, Phi2, AP;
    PetscReal *G, *g, *W2, *WW2;

    PetscCall(PetscMalloc4(nf * nf, &G, nf, &g, nf * nf, &W2, nr * nf, &WW2));
    PetscCall(MatCreateDense(PetscObjectComm((PetscObject)red), m, PETSC_DECIDE, PETSC_DETERMINE, nf, NULL, &Phi1));
    PetscCall(MatDenseGetLDA(red->T, &ldt));
    PetscCall(MatDenseGetArrayRead(red->T, &t));
    PetscCall(MatDenseGetArrayWrite(Phi1, &phi));
    PetscCall(CmsGemm("N", m, nf, nr, t, ldt, W, nr, phi, m));
    PetscCall(MatDenseRestoreArrayWrite(Phi1, &phi));
    PetscCall(MatDenseRestoreArrayRead(red->T, &t));
    PetscCall(MatAssemblyBegin(Phi1, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(Phi1, MAT_FINAL_ASSEMBLY));
    PetscCall(CmsMatMatMult(red->M, Phi1, MAT_INITIAL_MATRIX, &AP));
    PetscCall(CmsDenseLocalGram(Phi1, AP, G));
    PetscCall(MatDestroy(&AP));
    PetscCall(CmsDenseSymEig(nf, G, g));
    for (PetscInt j = 0; j < nf; j++) {
      PetscCheck(g[j] > 0, PetscObjectComm((PetscObject)red), PETSC_ERR_NOT_CONVERGED, "orthonormalization: the basis lost its independence (Gram eigenvalue %g)", (double)g[j]);
      for (PetscInt i = 0; i < nf; i++) W2[i + j * nf] = G[i + j * nf] / PetscSqrtReal(g[j]);
    }
    PetscCall(MatCreateDense(PetscObjectComm((PetscObject)red), m, PETSC_DECIDE, PETSC_DETERMINE, nf, NULL, &Phi2));
    PetscCall(CmsDenseAddProduct(Phi2, 0.0, 1.0, Phi1, W2));
    PetscCall(MatDestroy(&Phi1));
    PetscCall(CmsMatMatMult(red->K, Phi2, MAT_INITIAL_MATRIX, &AP));
    PetscCall(PetscMalloc1(nf * nf, &Kw));
    PetscCall(CmsDenseLocalGram(Phi2, AP, Kw));
    PetscCall(MatDestroy(&AP));
    CmsDenseSymmetrize(nf, Kw);
    PetscCall(CmsDenseSymEig(nf, Kw, lam));
    PetscCall(MatDestroy(&red->Phi));
    PetscCall(MatCreateDense(PetscObjectComm((PetscObject)red), m, PETSC_DECIDE, PETSC_DETERMINE, nf, NULL, &red->Phi));
    PetscCall(PetscObjectSetName((PetscObject)red->Phi, "modes"));
    PetscCall(CmsDenseAddProduct(red->Phi, 0.0, 1.0, Phi2, Kw));
    PetscCall(MatDestroy(&Phi2));
    PetscCall(PetscFree(red->Q));
    PetscCall(PetscMalloc1(nr * nf, &red->Q));
    PetscCall(CmsGemmShared(PetscObjectComm((PetscObject)red), "N", nr, nf, nf, W, nr, W2, nf, WW2));
    PetscCall(CmsGemmShared(PetscObjectComm((PetscObject)red), "N", nr, nf, nf, WW2, nr, Kw, nf, red->Q));
    PetscCall(PetscFree4(G, g, W2, WW2));
  }
  }
  PetscCall(PetscMalloc1(nf, &flip));
  PetscCall(CmsDenseFixSigns(red->Phi, red->sign_w, flip));
  for (PetscInt j = 0; j < nf; j++)
    for (PetscInt i = 0; i < nr; i++) red->Q[i + j * nr] *= flip[j];
  PetscCall(PetscFree(flip));

  /* classification: rigid up to RigidThreshold, elastic up to the cutoff, boundary above */
  PetscCall(AllocFinal(red, nf));
  for (PetscInt j = 0; j < nf; j++) lmax = PetscMax(lmax, lam[j]);
  /* zero within the relative tolerance, the round-off floor of the reduced problem, or the
     absolute error of a shifted eigensolve (1e-6 |sigma|, about 1e-14 of the mesh's largest
     eigenvalue): indistinguishable from 0 */
  rtol2       = RigidThreshold(red, lmax);
  red->nrigid = 0;
  /* CMS bases (with constraint/attachment modes): a mode above the cutoff, the highest retained
     normal-mode eigenvalue, is a boundary eigenvector; below it, an approximation of a normal
     mode of the unconstrained body (elastic). */
  for (PetscInt j = 0; j < nr; j++)
    if (red->raw_kind[j] == CMS_RAW_NORMAL) lcut = PetscMax(lcut, red->raw_lambda[j]);
  if (red->nb == 0) lcut = PETSC_MAX_REAL;
  for (PetscInt j = 0; j < nf; j++) {
    /* rigid eigenvalues carry the eigensolver's absolute error, of the order of tol |sigma| */
    PetscCheck(lam[j] >= -rtol2, PetscObjectComm((PetscObject)red), PETSC_ERR_NOT_CONVERGED, "orthonormalization: eigenvalue %g of mode %" PetscInt_FMT " is negative beyond round-off (raw basis ill-conditioned)", (double)lam[j], j + 1);
    red->lambda[j]    = lam[j];
    red->gen_mass[j]  = 1.0;
    red->gen_stiff[j] = lam[j];
    red->kind[j]      = lam[j] <= rtol2 ? CMS_MODE_RIGID : (lam[j] <= lcut * (1 + 1e-8) ? CMS_MODE_ELASTIC : CMS_MODE_BOUNDARY);
    red->enabled[j]   = red->kind[j] != CMS_MODE_RIGID;
    if (red->kind[j] == CMS_MODE_RIGID) red->nrigid++;
  }
  if (red->nrigid > red->max_rigid) PetscCall(MechanismError(red, rtol2, lmax));
  red->nrigid_span = red->nrigid;
  SetFrequencies(red);
  PetscCall(CanonicalRigidBasis(red));
  SetOrigins(red);
  PetscCall(PetscFree(Kw));
  PetscCall(PetscFree6(d, Ms, s, W, KW, lam));
  PetscCall(CheckRigidKept(red, fail, len)); /* after the frees */
  PetscFunctionReturn(0);
}

/* The orthonormalization with the rigid-body motions kept. Directions light in the mass norm but
   not dependent (the constraint modes of a thin plate attached on an edge: the scaled reduced
   mass singular to about (t/L)^4) are removed by the default -cms_dependent_tol and take rigid
   motion away; unless the user chose the tolerance, the orthonormalization is repeated once with
   CMS_DEPENDENT_RETRY, near the round-off of the scaled reduced mass (the two-pass path restores
   M-orthonormality on the full vectors), and the run says so. */
#define CMS_DEPENDENT_RETRY 1e-14

PetscErrorCode CmsReductionOrthonormalize(CmsReduction red)
{
  char fail[1024] = "";

  PetscFunctionBeginUser;
  PetscCall(OrthonormalizeOnce(red, fail, sizeof(fail)));
  if (fail[0] && !red->dependent_tol_set && red->dependent_tol > CMS_DEPENDENT_RETRY) {
    PetscCall(PetscFPrintf(PetscObjectComm((PetscObject)red), PETSC_STDERR, "flexcms: note: removing %" PetscInt_FMT " raw direction(s) light in the reduced mass took rigid-body motion away (they are not dependent): orthonormalized again with -cms_dependent_tol %g\n", red->ndependent, (double)CMS_DEPENDENT_RETRY));
    red->dependent_tol = CMS_DEPENDENT_RETRY;
    fail[0]            = 0;
    PetscCall(OrthonormalizeOnce(red, fail, sizeof(fail)));
  }
  PetscCheck(!fail[0], PetscObjectComm((PetscObject)red), PETSC_ERR_USER_INPUT, "%s", fail);
  PetscFunctionReturn(0);
}

/* The rigid-body motions a raw basis spans: the eigenvalues of (Khat, Mhat) that the rigid
   classification of the orthonormalization would call zero, computed the same way at the reduced
   level (scaled Mhat, its independent directions W, the eigenvalues of W^T Khat W). A raw basis
   of a free part spans its 6 rigid motions (Craig-Bampton: in the constraint modes), which a
   model handed to a multibody code must not contain: its modal stiffness is singular. */
static PetscErrorCode RawRigidSpan(CmsReduction red, PetscInt *count)
{
  PetscInt   nr = red->nr, nf = 0;
  PetscReal *d, *Ms, *s, *W, *KW, *Kw, *lam, smax = 0, lmax = 0, rtol2;

  PetscFunctionBeginUser;
  *count = 0;
  PetscCall(PetscMalloc6(nr, &d, nr * nr, &Ms, nr, &s, nr * nr, &W, nr * nr, &KW, nr, &lam));
  PetscCall(IndependentDirections(red, d, Ms, s, W, &smax, &nf));
  PetscCall(PetscMalloc1(PetscMax(nf * nf, 1), &Kw));
  if (nf) {
    PetscCall(CmsGemmShared(PetscObjectComm((PetscObject)red), "N", nr, nf, nr, red->Khat, nr, W, nr, KW));
    PetscCall(CmsGemmShared(PetscObjectComm((PetscObject)red), "T", nf, nf, nr, W, nr, KW, nr, Kw));
    CmsDenseSymmetrize(nf, Kw);
    PetscCall(CmsDenseSymEig(nf, Kw, lam));
  }
  for (PetscInt j = 0; j < nf; j++) lmax = PetscMax(lmax, lam[j]);
  rtol2 = RigidThreshold(red, lmax);
  for (PetscInt j = 0; j < nf; j++) *count += lam[j] <= rtol2;
  PetscCall(PetscFree(Kw));
  PetscCall(PetscFree6(d, Ms, s, W, KW, lam));
  PetscFunctionReturn(0);
}

/* Orthonormalization off: the final basis is the raw one, each mode with its Rayleigh quotient. */
PetscErrorCode CmsReductionRawAsFinal(CmsReduction red)
{
  PetscInt nr = red->nr;

  PetscFunctionBeginUser;
  PetscCall(AllocFinal(red, nr));
  PetscCall(PetscFree(red->Q));
  PetscCall(PetscCalloc1(nr * nr, &red->Q));
  PetscCall(MatDestroy(&red->Phi));
  PetscCall(PetscObjectReference((PetscObject)red->T));
  red->Phi    = red->T;
  red->nrigid = 0;
  for (PetscInt j = 0; j < nr; j++) {
    red->Q[j + j * nr] = 1;
    red->gen_mass[j]   = red->Mhat[j + j * nr];
    red->gen_stiff[j]  = red->Khat[j + j * nr];
    red->lambda[j]     = red->gen_mass[j] > 0 ? red->gen_stiff[j] / red->gen_mass[j] : 0;
    red->kind[j]       = red->raw_kind[j] == CMS_RAW_CONSTRAINT ? CMS_MODE_CONSTRAINT : CMS_MODE_NORMAL;
    red->enabled[j]    = PETSC_TRUE;
  }
  SetFrequencies(red);
  SetOrigins(red);
  PetscCall(RawRigidSpan(red, &red->nrigid_span));
  PetscFunctionReturn(0);
}
