/* Craig-Bampton (eq. 14): constraint modes Psi = -K_ii^{-1} K_ib and fixed-boundary normal modes
   of (K_ii, M_ii), both from ONE numeric factorization of K_ii. */
#include "flexcms.h"

static PetscErrorCode BuildCB(CmsReduction red, CmsTimer *timer)
{
  MPI_Comm          comm = red->comm;
  IS                is_b = red->is_b, is_i;
  Mat               Kii, Mii, B, X0 = NULL, Bx, Y;
  Vec               wi = NULL;
  CmsFactor         f;
  CmsEigenResult    eig;
  PetscInt          rstart, rend, nb, ni, nm = red->nmodes, nb_loc, ni_loc, bstart = 0, nx = 0;
  const PetscInt   *ib, *ii;
  PetscScalar      *t;
  const PetscScalar *psi, *phi;
  PetscInt          ldt, ldpsi, ldphi;

  PetscFunctionBeginUser;
  PetscCall(MatGetOwnershipRange(red->K, &rstart, &rend));
  PetscCheck(is_b, comm, PETSC_ERR_USER_INPUT, "-cms_method cb needs boundary DOF: give -interface group,...");
  PetscCall(ISGetSize(is_b, &nb));
  PetscCheck(nb > 0, comm, PETSC_ERR_USER_INPUT, "-cms_method cb needs boundary DOF: the -interface groups give none");
  PetscCall(ISComplement(is_b, rstart, rend, &is_i));
  PetscCall(ISGetSize(is_i, &ni));
  PetscCall(ISGetLocalSize(is_i, &ni_loc));
  PetscCheck(ni > 0, comm, PETSC_ERR_USER_INPUT, "-cms_method cb: every free DOF is a boundary DOF, there is no interior");
  PetscCheck(nm <= ni, comm, PETSC_ERR_USER_INPUT, "-cms_nmodes %" PetscInt_FMT " exceeds the %" PetscInt_FMT " interior DOF", nm, ni);
  PetscCall(CmsMatSplitInterior(red->K, is_i, is_b, &Kii, &B)); /* B = K_ib, dense */
  PetscCall(CmsMatSplitInterior(red->M, is_i, is_b, &Mii, NULL));
  if (red->fmax > 0) {
    PetscCall(CmsReductionModesBelowFmax(red, Kii, Mii, 0, &nm));
    PetscCheck(nm <= ni, comm, PETSC_ERR_USER_INPUT, "-cms_fmax: %" PetscInt_FMT " fixed-boundary modes exceed the %" PetscInt_FMT " interior DOF", nm, ni);
  }

  PetscCall(CmsFactorCreate(Kii, "factor_", red->nlag, timer, &f));
  PetscCall(CmsProgress(comm, "factorization of K_ii (%" PetscInt_FMT " DOF): %.2f s", ni, f.times.total));

  /* constraint modes: K_ii Psi = -K_ib, in blocks of right-hand sides; the eigensolver's start
     block X0 rides along (K_ii^{-1} M_ii X0 in the same passes over the factor, one block solve
     fewer): Y = [Psi, K_ii^{-1} M_ii X0] */
  PetscCall(CmsStagePush(timer, CMS_STAGE_CONSTRAINT));
  PetscCall(PetscMemzero(&eig, sizeof(eig)));
  PetscCall(CmsEigenBlockStart(&f, Mii, nm, "fixed_", &X0));
  if (X0) PetscCall(MatGetSize(X0, NULL, &nx));
  {
    Mat Bs;
    PetscCall(MatCreateDense(comm, ni_loc, PETSC_DECIDE, ni, nb + nx, NULL, &Y));
    PetscCall(MatCreateDense(comm, ni_loc, PETSC_DECIDE, ni, nb + nx, NULL, &Bx));
    PetscCall(MatDenseGetSubMatrix(Bx, PETSC_DECIDE, PETSC_DECIDE, 0, nb, &Bs));
    PetscCall(MatCopy(B, Bs, SAME_NONZERO_PATTERN));
    PetscCall(MatScale(Bs, -1.0));
    PetscCall(MatDenseRestoreSubMatrix(Bx, &Bs));
    if (X0) {
      PetscCall(MatDenseGetSubMatrix(Bx, PETSC_DECIDE, PETSC_DECIDE, nb, nb + nx, &Bs));
      PetscCall(CmsMatMatMult(Mii, X0, MAT_REUSE_MATRIX, &Bs));
      PetscCall(MatDenseRestoreSubMatrix(Bx, &Bs));
    }
    PetscCall(MatDestroy(&B));
    PetscCall(CmsFactorMatSolve(&f, Bx, Y, red->block_size, "constraint modes"));
    PetscCall(MatDestroy(&Bx));
  }
  PetscCall(CmsStagePop(timer));

  /* fixed-boundary normal modes on the same factor */
  PetscCall(CmsStagePush(timer, CMS_STAGE_EIGEN));
  if (nm > 0) {
    PetscErrorCode ierr;
    Mat            SX0 = NULL; /* a view of Y; the solver takes a copy */
    if (X0) PetscCall(MatDenseGetSubMatrix(Y, PETSC_DECIDE, PETSC_DECIDE, nb, nb + nx, &SX0));
    eig.start        = X0;
    eig.start_solved = SX0;
    ierr             = CmsEigenSolve(&f, Mii, 0.0, nm, 0, NULL, "fixed_", &eig);
    if (X0) PetscCall(MatDenseRestoreSubMatrix(Y, &SX0));
    PetscCall(MatDestroy(&X0));
    if (ierr) { /* release everything before reporting */
      PetscCall(MatDestroy(&Y));
      PetscCall(CmsFactorDestroy(&f));
      PetscCall(MatDestroy(&Kii));
      PetscCall(MatDestroy(&Mii));
      PetscCall(ISDestroy(&is_i));
      PetscCall(CmsStagePop(timer));
    }
    PetscCall(ierr);
    PetscCall(CmsReductionCheckFmax(red, &eig));
    if (red->sign_w) PetscCall(VecGetSubVector(red->sign_w, is_i, &wi));
    PetscCall(CmsBasisFixSigns(eig.V, wi, NULL));
    if (wi) PetscCall(VecRestoreSubVector(red->sign_w, is_i, &wi));
  }
  PetscCall(CmsStagePop(timer));

  /* T = [I 0; Psi Phi_in] in the equation numbering, boundary columns first */
  PetscCall(CmsReductionRecordRaw(red, nb, nb + nm, nb, nm > 0 ? &eig : NULL, &f));
  PetscCall(MatDestroy(&red->T));
  PetscCall(MatCreateDense(comm, rend - rstart, PETSC_DECIDE, PETSC_DETERMINE, nb + nm, NULL, &red->T));
  PetscCall(PetscObjectSetName((PetscObject)red->T, "cms_basis"));
  PetscCall(ISGetLocalSize(is_b, &nb_loc));
  PetscCall(CmsExclusiveScan(comm, nb_loc, &bstart));
  PetscCall(ISGetIndices(is_b, &ib));
  PetscCall(ISGetIndices(is_i, &ii));
  PetscCall(MatDenseGetLDA(red->T, &ldt));
  PetscCall(MatDenseGetArrayWrite(red->T, &t));
  PetscCall(PetscArrayzero(t, ldt * (nb + nm)));
  for (PetscInt k = 0; k < nb_loc; k++) t[(ib[k] - rstart) + (bstart + k) * ldt] = 1.0;
  PetscCall(MatDenseGetLDA(Y, &ldpsi)); /* Psi: the first nb columns of Y */
  PetscCall(MatDenseGetArrayRead(Y, &psi));
  for (PetscInt j = 0; j < nb; j++)
    for (PetscInt k = 0; k < ni_loc; k++) t[(ii[k] - rstart) + j * ldt] = psi[k + j * ldpsi];
  PetscCall(MatDenseRestoreArrayRead(Y, &psi));
  if (nm > 0) {
    PetscCall(MatDenseGetLDA(eig.V, &ldphi));
    PetscCall(MatDenseGetArrayRead(eig.V, &phi));
    for (PetscInt j = 0; j < nm; j++)
      for (PetscInt k = 0; k < ni_loc; k++) t[(ii[k] - rstart) + (nb + j) * ldt] = phi[k + j * ldphi];
    PetscCall(MatDenseRestoreArrayRead(eig.V, &phi));
  }
  PetscCall(MatDenseRestoreArrayWrite(red->T, &t));
  PetscCall(ISRestoreIndices(is_b, &ib));
  PetscCall(ISRestoreIndices(is_i, &ii));

  PetscCall(CmsEigenResultDestroy(&eig));
  PetscCall(MatDestroy(&Y));
  PetscCall(CmsFactorDestroy(&f));
  PetscCall(MatDestroy(&Kii));
  PetscCall(MatDestroy(&Mii));
  PetscCall(ISDestroy(&is_i));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionCreate_CB(CmsReduction red)
{
  PetscFunctionBeginUser;
  red->build = BuildCB;
  PetscFunctionReturn(0);
}
