/* Craig-Chang (eqs. 17-20; Craig and Chang, AIAA 77-405): rigid-body modes, free-interface
   normal modes and residual inertia-relief attachment modes, from ONE factorization of
   A = K - sigma M (sigma < 0 small: K of a free part is singular and is never factored).

   Attachment mode of boundary DOF j:  psi_j = G_r e_j,  G_r = P^T K^+ P - Phi_e Lambda_e^{-1} Phi_e^T,
   P = I - M Phi_r Phi_r^T (inertia relief), K^+ the elastic flexibility. With D = [Phi_r Phi_e]
   (M-orthonormal) and Q = I - M D D^T, G_r f is the solution y of K y = Q f that is M-orthogonal
   to D: the flexibility of the modes not retained. It is obtained exactly with the shifted factor
   by the fixed point  y <- Q^T A^{-1} (Q f - sigma M y)  (A y = K y - sigma M y), which contracts
   by |sigma| / (lambda_{nm+1} + |sigma|) per step: the retained modes, the slowest components,
   are not iterated on. Where |sigma| is not small against the retained eigenvalues (a very soft
   material next to a stiff one sets the automatic shift), A is factored once more with
   sigma' = -lambda_nm / 10 for this iteration. */
#include "flexcms.h"
#include <petscblaslapack.h>

/* Rigid-body modes: the combinations of the geometric motions R that K annihilates, checked by
   ||K phi|| <= rigid_check_tol ||K||_inf ||phi||, M-orthonormal. A supported part has none (or
   fewer than 6). */
PetscErrorCode CmsReductionRigidModes(CmsReduction red, Mat *Phir, PetscInt *nrig)
{
  Mat       MR, Rt, KRt;
  PetscReal G[36], s[6], Kr[36], mu[6], knorm, W[36], V[36], smax = 0, *acc;
  PetscInt  k = 0, nr = 0, n;

  PetscFunctionBeginUser;
  *Phir = NULL;
  *nrig = 0;
  if (!red->R) PetscFunctionReturn(0);
  PetscCall(MatGetLocalSize(red->R, &n, NULL));
  PetscCall(CmsMatMatMult(red->M, red->R, MAT_INITIAL_MATRIX, &MR));
  PetscCall(CmsDenseLocalGram(red->R, MR, G));
  PetscCall(MatDestroy(&MR));
  {
    PetscBLASInt six = 6, lwork = 36, info;
    PetscReal    work[36];
    LAPACKsyev_("V", "U", &six, G, &six, s, work, &lwork, &info);
    PetscCheck(!info, PETSC_COMM_SELF, PETSC_ERR_LIB, "dsyev failed");
  }
  for (PetscInt j = 0; j < 6; j++) smax = PetscMax(smax, s[j]);
  for (PetscInt j = 0; j < 6; j++)
    if (s[j] > 1e-12 * smax) {
      for (PetscInt i = 0; i < 6; i++) W[i + 6 * k] = G[i + 6 * j] / PetscSqrtReal(s[j]);
      k++;
    }
  /* Rt = R W: M-orthonormal geometric motions */
  PetscCall(MatCreateDense(red->comm, n, PETSC_DECIDE, PETSC_DETERMINE, k, NULL, &Rt));
  PetscCall(MatZeroEntries(Rt));
  {
    Mat Rk;
    PetscCall(MatDenseGetSubMatrix(red->R, PETSC_DECIDE, PETSC_DECIDE, 0, 6, &Rk));
    PetscCall(CmsDenseAddProduct(Rt, 0.0, 1.0, Rk, W));
    PetscCall(MatDenseRestoreSubMatrix(red->R, &Rk));
  }
  PetscCall(CmsMatMatMult(red->K, Rt, MAT_INITIAL_MATRIX, &KRt));
  PetscCall(CmsDenseLocalGram(Rt, KRt, Kr));
  {
    PetscBLASInt bk = (PetscBLASInt)k, lwork = 36, info;
    PetscReal    work[36];
    if (k) {
      LAPACKsyev_("V", "U", &bk, Kr, &bk, mu, work, &lwork, &info);
      PetscCheck(!info, PETSC_COMM_SELF, PETSC_ERR_LIB, "dsyev failed on the rigid motions' stiffness (info %d)", (int)info);
    }
  }
  /* ||K Rt v|| for each eigenvector v of Rt^T K Rt (||Rt v||_M = 1; ||Rt v||_2 measured too) */
  PetscCall(PetscCalloc1(2 * PetscMax(k, 1), &acc));
  {
    Mat KV, V0;
    PetscCall(MatCreateDense(red->comm, n, PETSC_DECIDE, PETSC_DETERMINE, k, NULL, &KV));
    PetscCall(MatCreateDense(red->comm, n, PETSC_DECIDE, PETSC_DETERMINE, k, NULL, &V0));
    PetscCall(CmsDenseAddProduct(KV, 0.0, 1.0, KRt, Kr));
    PetscCall(CmsDenseAddProduct(V0, 0.0, 1.0, Rt, Kr));
    PetscCall(MatGetColumnNorms(KV, NORM_2, acc));
    PetscCall(MatGetColumnNorms(V0, NORM_2, acc + k));
    PetscCall(MatNorm(red->K, NORM_INFINITY, &knorm));
    for (PetscInt j = 0; j < k; j++)
      /* K phi small against ||K||, and a Rayleigh quotient that is zero against the shift (the
         threshold of the rigid classification): the first test alone accepts e.g. a rotation
         about the clamped end of a slender beam, whose energy sits in one element */
      if (acc[j] <= red->rigid_check_tol * knorm * acc[k + j] && (red->shift == 0 || mu[j] <= 1e-6 * PetscAbsReal(red->shift))) {
        for (PetscInt i = 0; i < k; i++) V[i + k * nr] = Kr[i + k * j];
        nr++;
      }
    PetscCall(MatDestroy(&KV));
    if (nr) {
      PetscCall(MatCreateDense(red->comm, n, PETSC_DECIDE, PETSC_DETERMINE, nr, NULL, Phir));
      PetscCall(CmsDenseAddProduct(*Phir, 0.0, 1.0, Rt, V));
    }
    PetscCall(MatDestroy(&V0));
  }
  PetscCall(CmsProgress(red->comm, "rigid-body modes: %" PetscInt_FMT " of the 6 geometric motions are in the null space of K", nr));
  PetscCall(PetscFree(acc));
  PetscCall(MatDestroy(&KRt));
  PetscCall(MatDestroy(&Rt));
  *nrig = nr;
  PetscFunctionReturn(0);
}

#define MECHANISM_MSG "cc: the part has zero-energy deformation modes besides its %" PetscInt_FMT " rigid-body modes (a mechanism, e.g. pieces joined by a single node or edge, or loose elements): the residual flexibility does not exist; fix the mesh, or declare the zero modes with -cms_max_rigid"

/* Rows of the dense V at the boundary equations, as a replicated k x nb array (column-major). */
static PetscErrorCode BoundaryRows(Mat V, IS is_b, PetscInt rstart, PetscInt bstart, PetscInt nb, PetscReal **C)
{
  const PetscScalar *v;
  const PetscInt    *ib;
  PetscInt           k, nbl, ld;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(V, NULL, &k));
  PetscCall(PetscCalloc1(PetscMax(k * nb, 1), C));
  PetscCall(ISGetLocalSize(is_b, &nbl));
  PetscCall(ISGetIndices(is_b, &ib));
  PetscCall(MatDenseGetLDA(V, &ld));
  PetscCall(MatDenseGetArrayRead(V, &v));
  for (PetscInt q = 0; q < nbl; q++)
    for (PetscInt r = 0; r < k; r++) (*C)[r + (bstart + q) * k] = v[(ib[q] - rstart) + r * ld];
  PetscCall(MatDenseRestoreArrayRead(V, &v));
  PetscCall(ISRestoreIndices(is_b, &ib));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, *C, (PetscMPIInt)(k * nb), MPIU_REAL, MPIU_SUM, PetscObjectComm((PetscObject)V)));
  PetscFunctionReturn(0);
}

/* out = [parts[0] parts[1] ...] (dense, n local rows of N; NULL parts and parts without columns
   skipped). */
static PetscErrorCode ConcatColumns(MPI_Comm comm, PetscInt n, PetscInt N, PetscInt np, Mat parts[], Mat *out)
{
  PetscInt nc = 0, off = 0;

  PetscFunctionBeginUser;
  for (PetscInt p = 0; p < np; p++) {
    PetscInt c = 0;
    if (parts[p]) PetscCall(MatGetSize(parts[p], NULL, &c));
    nc += c;
  }
  PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, nc, NULL, out));
  for (PetscInt p = 0; p < np; p++) {
    PetscInt c = 0;
    Mat      sub;
    if (parts[p]) PetscCall(MatGetSize(parts[p], NULL, &c));
    if (!c) continue;
    PetscCall(MatDenseGetSubMatrix(*out, PETSC_DECIDE, PETSC_DECIDE, off, off + c, &sub));
    PetscCall(MatCopy(parts[p], sub, SAME_NONZERO_PATTERN));
    PetscCall(MatDenseRestoreSubMatrix(*out, &sub));
    off += c;
  }
  PetscFunctionReturn(0);
}

/* The work objects of BuildCC, released on success and on the error paths alike. */
static PetscErrorCode ReleaseWork(CmsEigenResult *eig, PetscInt nmat, Mat *mats[], Vec **defl, PetscInt ndefl, CmsFactor *f)
{
  PetscFunctionBeginUser;
  PetscCall(CmsEigenResultDestroy(eig));
  for (PetscInt k = 0; k < nmat; k++) PetscCall(MatDestroy(mats[k]));
  for (PetscInt j = 0; j < ndefl; j++) PetscCall(VecDestroy(&(*defl)[j]));
  PetscCall(PetscFree(*defl));
  PetscCall(CmsFactorDestroy(f));
  PetscFunctionReturn(0);
}

static PetscErrorCode BuildCC(CmsReduction red, CmsTimer *timer)
{
  MPI_Comm       comm = red->comm;
  Mat            A, Phir = NULL, F, Y, Ynew, MY, Dm = NULL, MDm = NULL;
  CmsFactor      f;
  PetscBool      mechanism = PETSC_FALSE;
  CmsEigenResult eig, ee = {0};
  Vec           *defl = NULL;
  Mat            Ve   = NULL;
  PetscInt       extra, nz = 0, ndefl = 0, nd;
  PetscInt       N, n, nm = red->nmodes, nb, nbl, nrig, rstart, bstart = 0, its;
  PetscReal      sigma, *C, diff = 0;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(red->K, &N, NULL));
  PetscCall(MatGetLocalSize(red->K, &n, NULL));
  PetscCall(MatGetOwnershipRange(red->K, &rstart, NULL));
  PetscCheck(red->is_b, comm, PETSC_ERR_USER_INPUT, "-cms_method cc needs boundary DOF: give -interface group,...");
  PetscCall(ISGetSize(red->is_b, &nb));
  PetscCheck(nb > 0, comm, PETSC_ERR_USER_INPUT, "-cms_method cc needs boundary DOF: the -interface groups give none");
  PetscCall(ISGetLocalSize(red->is_b, &nbl));
  PetscCall(CmsExclusiveScan(comm, nbl, &bstart));

  PetscCall(CmsReductionFactorShifted(red, timer, &A, &f));
  sigma = red->shift;

  /* rigid-body modes */
  PetscCall(CmsStagePush(timer, CMS_STAGE_EIGEN));
  PetscCall(CmsReductionRigidModes(red, &Phir, &nrig));
  PetscCall(CmsReductionModesBelowFmax(red, red->K, red->M, nrig, &nm));
  PetscCheck(nm + nrig + nb <= N, comm, PETSC_ERR_USER_INPUT, "-cms_nmodes %" PetscInt_FMT " + %" PetscInt_FMT " rigid + %" PetscInt_FMT " boundary DOF exceed the %" PetscInt_FMT " free DOF", nm, nrig, nb, N);
  if (nrig) {
    ndefl = nrig;
    PetscCall(CmsDenseColumnsToVecs(Phir, nrig, &defl));
  }
  PetscCall(CmsStagePop(timer));

  /* free-interface modes first; the EPS is kept so that the shared KSP stays set up for the
     attachment solves. With -cms_max_rigid above the rigid count, zero modes beyond the rigid
     ones (declared mechanisms) are found here and join the rigid modes for the inertia relief. */
  PetscCall(CmsStagePush(timer, CMS_STAGE_EIGEN));
  extra = PetscMax(0, red->max_rigid - nrig);
  PetscCall(PetscMemzero(&eig, sizeof(eig)));
  eig.keep = PETSC_TRUE;
  if (nm + extra > 0) {
    PetscReal thr;
    PetscCall(CmsEigenSolve(&f, red->M, sigma, nm + extra, nrig, defl, red->eig_prefix, &eig));
    PetscCall(CmsBasisFixSigns(eig.V, red->sign_w, NULL));
    thr = PetscMax(red->rigid_tol * red->rigid_tol * eig.lambda[eig.nconv - 1], 1e-6 * PetscAbsReal(sigma));
    while (nz < extra && eig.lambda[nz] <= thr) nz++;
  }
  if (nz) { /* Phir <- [Phir, mechanism modes] */
    Mat parts[2] = {Phir, NULL}, P2;
    PetscCall(MatDenseGetSubMatrix(eig.V, PETSC_DECIDE, PETSC_DECIDE, 0, nz, &parts[1]));
    PetscCall(ConcatColumns(comm, n, N, 2, parts, &P2));
    PetscCall(MatDenseRestoreSubMatrix(eig.V, &parts[1]));
    PetscCall(MatDestroy(&Phir));
    Phir = P2;
    PetscCall(CmsProgress(comm, "cc: %" PetscInt_FMT " declared zero-energy (mechanism) mode(s) join the %" PetscInt_FMT " rigid-body modes", nz, nrig));
    nrig += nz;
  }
  /* the nm elastic free-interface modes follow the zero ones */
  if (nm > 0) {
    Mat src;
    PetscCall(MatDenseGetSubMatrix(eig.V, PETSC_DECIDE, PETSC_DECIDE, nz, nz + nm, &src));
    PetscCall(ConcatColumns(comm, n, N, 1, &src, &Ve));
    PetscCall(MatDenseRestoreSubMatrix(eig.V, &src));
    ee.V      = Ve;
    ee.lambda = eig.lambda + nz;
    ee.resid  = eig.resid + nz;
    ee.nconv  = nm;
    ee.its    = eig.its;
  }
  PetscCall(CmsStagePop(timer));

  /* an undeclared zero mode among the retained ones: a mechanism (the flexibility does not exist) */
  if (nm > 0 && ee.lambda[0] <= PetscMax(red->rigid_tol * red->rigid_tol * ee.lambda[nm - 1], 1e-6 * PetscAbsReal(sigma))) mechanism = PETSC_TRUE;
  if (mechanism) {
    Mat *mats[] = {&Ve, &Phir, &A};
    PetscCall(ReleaseWork(&eig, 3, mats, &defl, ndefl, &f));
  }
  PetscCheck(!mechanism, comm, PETSC_ERR_USER_INPUT, MECHANISM_MSG, nrig);

  /* D = [Phi_r Phi_e], M D */
  nd = nrig + nm;
  if (nd) {
    Mat parts[2] = {Phir, Ve};
    PetscCall(ConcatColumns(comm, n, N, 2, parts, &Dm));
    PetscCall(CmsMatMatMult(red->M, Dm, MAT_INITIAL_MATRIX, &MDm));
  }

  /* the iteration contracts by at most q = |sigma| / (lambda_nm + |sigma|) per step; above 1/2
     (more than about 50 steps) a second factorization with sigma' = -lambda_nm / 10 (q < 0.1)
     costs less than the steps it saves (the shift stays above 1e-5 |sigma|, i.e. far above the
     round-off of K's null space). It replaces the first one, which the eigensolver is done with
     (and SLEPc's kept EPS with it), so that the two factors are never held at once; the
     attachment iteration uses sigma' from here on. */
  if (nm > 0 && red->cc_refactor) {
    PetscReal lref = ee.lambda[nm - 1], q = PetscAbsReal(sigma) / (lref + PetscAbsReal(sigma));
    PetscReal s2 = -PetscMax(0.1 * lref, 1e-5 * PetscAbsReal(sigma));
    if (q > 0.5 && s2 > sigma) {
      CmsFactorTimes first = f.times;
      PetscCall(CmsProgress(comm, "cc: the shift %g is large against the retained eigenvalues (lambda_%" PetscInt_FMT " = %g): the flexibility iteration would contract by %.3f per step; K - sigma' M factored again with sigma' = %g", (double)sigma, nm, (double)lref, (double)q, (double)s2));
      PetscCall(EPSDestroy(&eig.eps));
      PetscCall(CmsFactorDestroy(&f));
      PetscCall(MatDestroy(&A));
      PetscCall(CmsReductionFactorAt(red, s2, timer, &A, &f));
      CmsFactorTimesAdd(&f.times, &first);
      sigma = s2;
    }
  }

  /* residual inertia-relief attachment modes */
  PetscCall(CmsStagePush(timer, CMS_STAGE_CONSTRAINT));
  PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, nb, NULL, &F));
  PetscCall(MatZeroEntries(F));
  {
    const PetscInt *ib;
    PetscCall(ISGetIndices(red->is_b, &ib));
    for (PetscInt q = 0; q < nbl; q++) PetscCall(MatSetValue(F, ib[q], bstart + q, 1.0, INSERT_VALUES));
    PetscCall(ISRestoreIndices(red->is_b, &ib));
    PetscCall(MatAssemblyBegin(F, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(F, MAT_FINAL_ASSEMBLY));
  }
  if (nd) { /* F = Q E = E - M D D[b,:]^T */
    PetscCall(BoundaryRows(Dm, red->is_b, rstart, bstart, nb, &C));
    PetscCall(CmsDenseAddProduct(F, 1.0, -1.0, MDm, C));
    PetscCall(PetscFree(C));
  }
  PetscCall(MatDuplicate(F, MAT_DO_NOT_COPY_VALUES, &Y));
  PetscCall(MatDuplicate(F, MAT_DO_NOT_COPY_VALUES, &Ynew));
  PetscCall(CmsFactorMatSolve(&f, F, Y, red->block_size, "attachment modes"));
  if (nd) PetscCall(CmsDenseProjectOut(Y, Dm, MDm, NULL));
  MY = NULL;
  {
    for (its = 1; its <= 100; its++) {
      PetscReal ny, prev = diff;
      PetscCall(CmsMatMatMult(red->M, Y, MY ? MAT_REUSE_MATRIX : MAT_INITIAL_MATRIX, &MY));
      PetscCall(MatAYPX(MY, -sigma, F, SAME_NONZERO_PATTERN)); /* MY <- F - sigma M Y */
      PetscCall(CmsFactorMatSolve(&f, MY, Ynew, red->block_size, NULL));
      if (nd) PetscCall(CmsDenseProjectOut(Ynew, Dm, MDm, NULL));
      PetscCall(MatAXPY(Y, -1.0, Ynew, SAME_NONZERO_PATTERN));
      PetscCall(MatNorm(Y, NORM_FROBENIUS, &diff));
      PetscCall(MatNorm(Ynew, NORM_FROBENIUS, &ny));
      PetscCall(MatCopy(Ynew, Y, SAME_NONZERO_PATTERN));
      diff /= ny;
      if (diff < 1e-14) break;
      /* no contraction: K has a null direction beyond the rigid modes (a mechanism) */
      if (its >= 4 && diff >= 0.9 * prev) {
        mechanism = PETSC_TRUE;
        break;
      }
    }
    if (mechanism || diff >= 1e-10) { /* release everything before reporting */
      Mat *mats[] = {&Ve, &MY, &Y, &Ynew, &F, &Phir, &A, &Dm, &MDm};
      PetscCall(ReleaseWork(&eig, 9, mats, &defl, ndefl, &f));
      PetscCall(CmsStagePop(timer));
    }
    PetscCheck(!mechanism, comm, PETSC_ERR_USER_INPUT, MECHANISM_MSG, nrig);
    PetscCheck(diff < 1e-10, comm, PETSC_ERR_NOT_CONVERGED, "cc: the deflated flexibility iteration did not converge (relative change %g after %" PetscInt_FMT " iterations): the shift is too large for this part; lower -cms_shift_rel", (double)diff, its);
  }
  red->attach_its = PetscMin(its, 100); /* its is 101 when the loop ran out */
  PetscCall(CmsProgress(comm, "attachment modes: flexibility converged in %" PetscInt_FMT " iterations (relative change %.1e)", its, (double)diff));
  PetscCall(CmsStagePop(timer));

  /* T = [Phi_r | Phi_e | Psi] */
  PetscCall(CmsReductionRecordRaw(red, nb, nrig + nm + nb, nrig, nm > 0 ? &ee : NULL, &f.times));
  for (PetscInt j = 0; j < red->nr; j++) red->raw_kind[j] = j < nrig ? CMS_RAW_RIGID : (j < nrig + nm ? CMS_RAW_NORMAL : CMS_RAW_ATTACHMENT);
  PetscCall(MatDestroy(&red->T));
  {
    Mat parts[3] = {Phir, Ve, Y};
    PetscCall(ConcatColumns(comm, n, N, 3, parts, &red->T));
  }
  PetscCall(PetscObjectSetName((PetscObject)red->T, "cms_basis"));
  {
    Mat *mats[] = {&Ve, &MY, &Y, &Ynew, &F, &Phir, &A, &Dm, &MDm};
    PetscCall(ReleaseWork(&eig, 9, mats, &defl, ndefl, &f));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionCreate_CC(CmsReduction red)
{
  PetscFunctionBeginUser;
  red->build      = BuildCC;
  red->eig_prefix = "free_"; /* free-interface modes */
  PetscFunctionReturn(0);
}
