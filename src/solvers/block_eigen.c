/* A block shift-invert Krylov eigensolver on the shared factorization: every application of the
   operator A^{-1} M is one MatMatSolve with a block of right-hand sides (MUMPS solves many
   right-hand sides per pass over the factor, several times faster per vector than one at a
   time), followed by block Gram-Schmidt in the M inner product and a Rayleigh-Ritz step with
   K = A + sigma M. Restarted with the best Ritz vectors until the nev lowest pairs converge:
   ||K x - lambda M x|| <= tol ||K x||. */
#include "flexcms.h"
#include <petscblaslapack.h>

static PetscLogEvent CMS_EVENT_BLOCK_ORTH = 0, CMS_EVENT_BLOCK_RR = 0;

/* Deterministic start vectors, independent of the partition: a hash of (row, column). */
static PetscReal StartValue(PetscInt i, PetscInt j)
{
  uint64_t z = (uint64_t)i * 0x9E3779B97F4A7C15ULL + (uint64_t)(j + 1) * 0xD1B54A32D192ED03ULL;
  z          = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z          = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z          = z ^ (z >> 31);
  return (PetscReal)(z >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/* Symmetric eigen-decomposition in place, ascending. */
static PetscErrorCode SymEig(PetscInt n, PetscReal A[], PetscReal w[])
{
  PetscBLASInt bn, lwork = -1, info;
  PetscReal    wq, *work;

  PetscFunctionBeginUser;
  if (!n) PetscFunctionReturn(0);
  PetscCall(PetscBLASIntCast(n, &bn));
  PetscCallBLAS("LAPACKsyev", LAPACKsyev_("V", "U", &bn, A, &bn, w, &wq, &lwork, &info));
  lwork = (PetscBLASInt)wq;
  PetscCall(PetscMalloc1(lwork, &work));
  PetscCallBLAS("LAPACKsyev", LAPACKsyev_("V", "U", &bn, A, &bn, w, work, &lwork, &info));
  PetscCall(PetscFree(work));
  PetscCheck(!info, PETSC_COMM_SELF, PETSC_ERR_LIB, "dsyev failed (%d)", (int)info);
  PetscFunctionReturn(0);
}

/* W <- W - V C with C = (MV)^T W (twice: classical Gram-Schmidt with re-orthogonalization). */
static PetscErrorCode OrthAgainst(Mat W, Mat V, Mat MV)
{
  PetscInt   k, m;
  PetscReal *C;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(V, NULL, &k));
  PetscCall(MatGetSize(W, NULL, &m));
  if (!k || !m) PetscFunctionReturn(0);
  PetscCall(PetscMalloc1(k * m, &C));
  for (PetscInt pass = 0; pass < 2; pass++) {
    PetscCall(CmsDenseLocalGram(MV, W, C));
    PetscCall(CmsDenseAddProduct(W, 1.0, -1.0, V, C));
  }
  PetscCall(PetscFree(C));
  PetscFunctionReturn(0);
}

/* M-orthonormalize the columns of W in place (SVQB, twice); MW = M W on entry and on exit
   (updated by the same column transformation, no further products with M); returns the number
   of independent columns kept (first *kept columns of W, MW). */
static PetscErrorCode SVQB(Mat Mop, Mat W, Mat MW, PetscInt *kept)
{
  PetscInt   m, k = 0;
  PetscReal *G, *s, *U;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(W, NULL, &m));
  PetscCall(PetscMalloc3(m * m, &G, m, &s, m * m, &U));
  for (PetscInt pass = 0; pass < 2; pass++) {
    PetscReal smax = 0;
    PetscCall(CmsDenseLocalGram(W, MW, G));
    PetscCall(SymEig(m, G, s));
    for (PetscInt j = 0; j < m; j++) smax = PetscMax(smax, s[j]);
    PetscCall(PetscArrayzero(U, m * m));
    k = 0;
    /* largest first, drop directions below 1e-12 of the largest (rank loss) */
    for (PetscInt j = m - 1; j >= 0; j--)
      if (s[j] > 1e-12 * smax) {
        for (PetscInt i = 0; i < m; i++) U[i + k * m] = G[i + j * m] / PetscSqrtReal(s[j]);
        k++;
      }
    PetscCall(CmsDenseAddProduct(W, 0.0, 1.0, W, U)); /* W <- W U (columns beyond k become zero) */
    PetscCall(CmsDenseAddProduct(MW, 0.0, 1.0, MW, U));
  }
  (void)Mop;
  PetscCall(PetscFree3(G, s, U));
  *kept = k;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsEigenSolveBlock(CmsFactor *f, Mat B, PetscReal sigma, PetscInt nev, Mat D, const char prefix[], CmsEigenResult *res)
{
  MPI_Comm   comm = PetscObjectComm((PetscObject)B);
  PetscInt   n, N, b, s = 3, maxit = 30, ncv, nv, it, nconv = 0, rstart, ndefl = 0;
  PetscReal  tol = 1e-7, *H, *lam, *acc;
  Mat        V, MV, AV, W, MW, MD = NULL, X, AX, MX;
  PetscBool  flg;
  char       opt[128];

  PetscFunctionBeginUser;
  if (!CMS_EVENT_BLOCK_ORTH) {
    PetscCall(PetscLogEventRegister("CmsBlockOrth", MAT_CLASSID, &CMS_EVENT_BLOCK_ORTH));
    PetscCall(PetscLogEventRegister("CmsBlockRR", MAT_CLASSID, &CMS_EVENT_BLOCK_RR));
  }
  PetscCall(PetscMemzero(res, sizeof(*res)));
  PetscCall(MatGetSize(B, &N, NULL));
  PetscCall(MatGetLocalSize(B, &n, NULL));
  PetscCall(MatGetOwnershipRange(B, &rstart, NULL));
  if (D) PetscCall(MatGetSize(D, NULL, &ndefl));
  b = nev + PetscMax(4, nev / 2);
  PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%sblock_size", prefix));
  PetscCall(PetscOptionsGetInt(NULL, NULL, opt, &b, &flg));
  PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%sblock_steps", prefix));
  PetscCall(PetscOptionsGetInt(NULL, NULL, opt, &s, &flg));
  PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%sblock_tol", prefix));
  PetscCall(PetscOptionsGetReal(NULL, NULL, opt, &tol, &flg));
  PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%sblock_max_it", prefix));
  PetscCall(PetscOptionsGetInt(NULL, NULL, opt, &maxit, &flg));
  b   = PetscMin(PetscMax(b, nev), N - ndefl);
  s   = PetscMax(1, s);
  ncv = PetscMin((s + 1) * b, N - ndefl);
  PetscCheck(nev > 0 && nev <= N - ndefl, comm, PETSC_ERR_USER_INPUT, "%" PetscInt_FMT " modes requested from a problem with %" PetscInt_FMT " DOF", nev, N - ndefl);

  PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, ncv, NULL, &V));
  PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, ncv, NULL, &MV));
  PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, b, NULL, &X));
  PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, b, NULL, &MX));
  PetscCall(MatZeroEntries(V));
  PetscCall(MatZeroEntries(MV));
  if (D) PetscCall(MatMatMult(B, D, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &MD));
  /* start block */
  {
    PetscScalar *x;
    PetscInt     ld;
    PetscCall(MatDenseGetLDA(X, &ld));
    PetscCall(MatDenseGetArrayWrite(X, &x));
    for (PetscInt j = 0; j < b; j++)
      for (PetscInt i = 0; i < n; i++) x[i + j * ld] = StartValue(rstart + i, j);
    PetscCall(MatDenseRestoreArrayWrite(X, &x));
    PetscCall(MatAssemblyBegin(X, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(X, MAT_FINAL_ASSEMBLY));
  }
  PetscCall(MatDestroy(&MX));
  PetscCall(MatMatMult(B, X, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &MX));
  PetscCall(PetscMalloc3(ncv * ncv, &H, ncv, &lam, 3 * ncv, &acc));
  for (it = 1; it <= maxit; it++) {
    PetscInt kb;
    /* V[:, 0:b] = M-orthonormal start block (orthogonal to the deflation space) */
    if (D) {
      PetscCall(OrthAgainst(X, D, MD));
      PetscCall(MatMatMult(B, X, MAT_REUSE_MATRIX, PETSC_DEFAULT, &MX));
    }
    PetscCall(PetscLogEventBegin(CMS_EVENT_BLOCK_ORTH, 0, 0, 0, 0));
    PetscCall(SVQB(B, X, MX, &kb));
    PetscCall(PetscLogEventEnd(CMS_EVENT_BLOCK_ORTH, 0, 0, 0, 0));
    nv = 0;
    {
      Mat Vk, MVk, Xk, MXk;
      PetscCall(MatDenseGetSubMatrix(V, PETSC_DECIDE, PETSC_DECIDE, 0, kb, &Vk));
      PetscCall(MatDenseGetSubMatrix(MV, PETSC_DECIDE, PETSC_DECIDE, 0, kb, &MVk));
      PetscCall(MatDenseGetSubMatrix(X, PETSC_DECIDE, PETSC_DECIDE, 0, kb, &Xk));
      PetscCall(MatDenseGetSubMatrix(MX, PETSC_DECIDE, PETSC_DECIDE, 0, kb, &MXk));
      PetscCall(MatCopy(Xk, Vk, SAME_NONZERO_PATTERN));
      PetscCall(MatCopy(MXk, MVk, SAME_NONZERO_PATTERN));
      PetscCall(MatDenseRestoreSubMatrix(X, &Xk));
      PetscCall(MatDenseRestoreSubMatrix(MX, &MXk));
      PetscCall(MatDenseRestoreSubMatrix(V, &Vk));
      PetscCall(MatDenseRestoreSubMatrix(MV, &MVk));
      nv = kb;
    }
    /* block Krylov steps: W = A^{-1} M V_last, orthogonalized against the basis */
    for (PetscInt step = 0, last = 0; step < s && nv < ncv; step++) {
      PetscInt nb = PetscMin(nv - last, ncv - nv), kw;
      Mat      MVl, Vall, MVall, Wk, MWk;
      if (nb <= 0) break;
      PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, nb, NULL, &W));
      PetscCall(MatDenseGetSubMatrix(MV, PETSC_DECIDE, PETSC_DECIDE, last, last + nb, &MVl));
      PetscCall(CmsFactorMatSolve(f, MVl, W, nb, NULL));
      PetscCall(MatDenseRestoreSubMatrix(MV, &MVl));
      PetscCall(PetscLogEventBegin(CMS_EVENT_BLOCK_ORTH, 0, 0, 0, 0));
      if (D) PetscCall(OrthAgainst(W, D, MD));
      PetscCall(MatDenseGetSubMatrix(V, PETSC_DECIDE, PETSC_DECIDE, 0, nv, &Vall));
      PetscCall(MatDenseGetSubMatrix(MV, PETSC_DECIDE, PETSC_DECIDE, 0, nv, &MVall));
      PetscCall(OrthAgainst(W, Vall, MVall));
      PetscCall(MatMatMult(B, W, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &MW));
      PetscCall(SVQB(B, W, MW, &kw));
      /* SVQB mixes columns only: one more Gram-Schmidt pass, applied to M W alike */
      {
        PetscInt   mw;
        PetscReal *C;
        PetscCall(MatGetSize(W, NULL, &mw));
        PetscCall(PetscMalloc1(nv * mw, &C));
        PetscCall(CmsDenseLocalGram(MVall, W, C));
        PetscCall(CmsDenseAddProduct(W, 1.0, -1.0, Vall, C));
        PetscCall(CmsDenseAddProduct(MW, 1.0, -1.0, MVall, C));
        PetscCall(PetscFree(C));
      }
      PetscCall(MatDenseRestoreSubMatrix(V, &Vall));
      PetscCall(MatDenseRestoreSubMatrix(MV, &MVall));
      PetscCall(PetscLogEventEnd(CMS_EVENT_BLOCK_ORTH, 0, 0, 0, 0));
      if (kw) {
        Mat Wsub, MWsub;
        PetscCall(MatDenseGetSubMatrix(V, PETSC_DECIDE, PETSC_DECIDE, nv, nv + kw, &Wk));
        PetscCall(MatDenseGetSubMatrix(MV, PETSC_DECIDE, PETSC_DECIDE, nv, nv + kw, &MWk));
        PetscCall(MatDenseGetSubMatrix(W, PETSC_DECIDE, PETSC_DECIDE, 0, kw, &Wsub));
        PetscCall(MatDenseGetSubMatrix(MW, PETSC_DECIDE, PETSC_DECIDE, 0, kw, &MWsub));
        PetscCall(MatCopy(Wsub, Wk, SAME_NONZERO_PATTERN));
        PetscCall(MatCopy(MWsub, MWk, SAME_NONZERO_PATTERN));
        PetscCall(MatDenseRestoreSubMatrix(W, &Wsub));
        PetscCall(MatDenseRestoreSubMatrix(MW, &MWsub));
        PetscCall(MatDenseRestoreSubMatrix(V, &Wk));
        PetscCall(MatDenseRestoreSubMatrix(MV, &MWk));
      }
      PetscCall(MatDestroy(&W));
      PetscCall(MatDestroy(&MW));
      last = nv;
      nv += kw;
      if (!kw) break;
    }
    /* Rayleigh-Ritz with K = A + sigma M on the M-orthonormal basis V[:, 0:nv] */
    PetscCall(PetscLogEventBegin(CMS_EVENT_BLOCK_RR, 0, 0, 0, 0));
    {
      Mat Vn, MVn;
      PetscCall(MatDenseGetSubMatrix(V, PETSC_DECIDE, PETSC_DECIDE, 0, nv, &Vn));
      PetscCall(MatDenseGetSubMatrix(MV, PETSC_DECIDE, PETSC_DECIDE, 0, nv, &MVn));
      PetscCall(MatMatMult(f->A, Vn, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &AV));
      PetscCall(CmsDenseLocalGram(Vn, AV, H));
      for (PetscInt j = 0; j < nv; j++) {
        for (PetscInt i = j + 1; i < nv; i++) H[i + j * nv] = H[j + i * nv] = 0.5 * (H[i + j * nv] + H[j + i * nv]);
      }
      PetscCall(SymEig(nv, H, lam)); /* eigenvalues of V^T A V = lambda - sigma, ascending */
      /* Ritz vectors X = V Y[:, 0:b], and their residuals K x - lambda M x = A x - (lambda - sigma) M x */
      {
        PetscInt nx = PetscMin(b, nv);
        PetscCall(MatDestroy(&X));
        PetscCall(MatDestroy(&MX));
        PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, nx, NULL, &X));
        PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, nx, NULL, &MX));
        PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, nx, NULL, &AX));
        PetscCall(CmsDenseAddProduct(X, 0.0, 1.0, Vn, H));
        PetscCall(CmsDenseAddProduct(MX, 0.0, 1.0, MVn, H));
        PetscCall(CmsDenseAddProduct(AX, 0.0, 1.0, AV, H));
        /* ||A x - mu M x||, ||A x + sigma M x|| per column */
        {
          const PetscScalar *ax, *mx;
          PetscInt           lda, ldm;
          PetscCall(PetscArrayzero(acc, 2 * nx));
          PetscCall(MatDenseGetLDA(AX, &lda));
          PetscCall(MatDenseGetLDA(MX, &ldm));
          PetscCall(MatDenseGetArrayRead(AX, &ax));
          PetscCall(MatDenseGetArrayRead(MX, &mx));
          for (PetscInt j = 0; j < nx; j++)
            for (PetscInt i = 0; i < n; i++) {
              PetscReal r = ax[i + j * lda] - lam[j] * mx[i + j * ldm], k = ax[i + j * lda] + sigma * mx[i + j * ldm];
              acc[2 * j] += r * r;
              acc[2 * j + 1] += k * k;
            }
          PetscCall(MatDenseRestoreArrayRead(AX, &ax));
          PetscCall(MatDenseRestoreArrayRead(MX, &mx));
          PetscCall(MPIU_Allreduce(MPI_IN_PLACE, acc, (PetscMPIInt)(2 * nx), MPIU_REAL, MPIU_SUM, comm));
        }
        PetscCall(MatDestroy(&AX));
        nconv = 0;
        while (nconv < nev && PetscSqrtReal(acc[2 * nconv]) <= tol * PetscSqrtReal(acc[2 * nconv + 1])) nconv++;
      }
      PetscCall(MatDestroy(&AV));
      PetscCall(MatDenseRestoreSubMatrix(V, &Vn));
      PetscCall(MatDenseRestoreSubMatrix(MV, &MVn));
    }
    PetscCall(PetscLogEventEnd(CMS_EVENT_BLOCK_RR, 0, 0, 0, 0));
    PetscCall(CmsProgress(comm, "%sblock: restart %" PetscInt_FMT ": %" PetscInt_FMT "/%" PetscInt_FMT " modes converged (basis %" PetscInt_FMT ", residual of mode %" PetscInt_FMT ": %.1e)", prefix, it, nconv, nev, nv, PetscMin(nconv + 1, nev), (double)(PetscSqrtReal(acc[2 * PetscMin(nconv, nev - 1)]) / PetscSqrtReal(acc[2 * PetscMin(nconv, nev - 1) + 1]))));
    if (nconv >= nev) break;
  }
  PetscCheck(nconv >= nev, comm, PETSC_ERR_NOT_CONVERGED, "block eigensolver %s: only %" PetscInt_FMT " of %" PetscInt_FMT " modes converged in %" PetscInt_FMT " restarts (raise -%sblock_max_it, -%sblock_size or -%sblock_steps)", prefix, nconv, nev, maxit, prefix, prefix, prefix);
  res->nconv = nev;
  res->its   = it;
  PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, nev, NULL, &res->V));
  {
    Mat Xn;
    PetscCall(MatDenseGetSubMatrix(X, PETSC_DECIDE, PETSC_DECIDE, 0, nev, &Xn));
    PetscCall(MatCopy(Xn, res->V, SAME_NONZERO_PATTERN));
    PetscCall(MatDenseRestoreSubMatrix(X, &Xn));
  }
  PetscCall(PetscMalloc2(nev, &res->lambda, nev, &res->resid));
  for (PetscInt j = 0; j < nev; j++) {
    res->lambda[j] = lam[j] + sigma;
    res->resid[j]  = PetscSqrtReal(acc[2 * j]) / PetscSqrtReal(acc[2 * j + 1]);
  }
  PetscCall(PetscFree3(H, lam, acc));
  PetscCall(MatDestroy(&V));
  PetscCall(MatDestroy(&MV));
  PetscCall(MatDestroy(&X));
  PetscCall(MatDestroy(&MX));
  PetscCall(MatDestroy(&MD));
  PetscFunctionReturn(0);
}
