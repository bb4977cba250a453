#pragma once
/* The eigensolver layer: the generalized symmetric eigenproblems of a reduction, K x = lambda M x
   for the nev eigenvalues nearest above a shift sigma, solved by SLEPc's EPS on the shared
   factorization of A = K - sigma M: the pencil (A, M) with shift-and-invert at 0, so the
   operator is exactly the factor's KSP and nothing is factored again; lambda = mu + sigma.

   The default EPS type is "blocklanczos" (registered here): a thick-restart block shift-invert
   Lanczos whose every operator application is one block solve on the factor. Any SLEPc type
   that works with STSINVERT on a GHEP (krylovschur, lanczos, ...) is one option away:
   -<prefix>eps_type krylovschur. */
#include <slepceps.h>
#include "cms_factor.h"

#define EPSBLOCKLANCZOS "blocklanczos"

/* Eigenpairs as a reduction takes them: B-normalized eigenvectors in a dense matrix V with the
   row layout of A, lambda in (rad/s)^2, resid the relative residuals
   ||K x - lambda M x|| / (max(|lambda|, |sigma|) ||M x||), dimensionless for every EPS type. */
typedef struct {
  PetscInt   nconv;
  Mat        V;
  PetscReal *lambda;
  PetscReal *resid;
  PetscInt   its;
} CmsEigenResult;

PetscErrorCode CmsEigenRegister(void);
/* An EPS with options prefix prefix for such a problem: GHEP, nearest the target 0, shift-and-
   invert at 0, type blocklanczos unless the options say otherwise; its options are read now, so
   a bad value is an input error before any work. */
PetscErrorCode CmsEigenCreate(MPI_Comm comm, const char prefix[], EPS *eps);
/* The problem: the factor f of A = K - sigma M, B = M, nev wanted eigenpairs, deflation vectors D
   (B-orthonormal columns, or NULL: the rigid-body modes of a free part). */
PetscErrorCode CmsEigenSetProblem(EPS eps, CmsFactor f, Mat B, PetscReal sigma, PetscInt nev, Mat D);
/* Solve (EPSSolve) and take the nev eigenpairs out (EPSGetConverged, EPSGetEigenpair); the
   factorization is checked unchanged (the operator must stay the one factored). */
PetscErrorCode CmsEigenSolve(EPS eps, CmsEigenResult *res);
PetscErrorCode CmsEigenResultDestroy(CmsEigenResult *res);

/* blocklanczos only (no-ops for other types): the start block for the problem set (partition-
   independent pseudo-random columns, as many as its block; *X NULL when the solver cannot take
   it: another type, RBE3 multipliers, deflation vectors, or -<prefix>eps_blocklanczos_start_shared
   false), for a caller that solves A^{-1} B X together with other right-hand sides of the same
   factor and hands X and the solution over before EPSSolve. */
PetscErrorCode EPSBlockLanczosGetStartBlock(EPS eps, Mat *X);
PetscErrorCode EPSBlockLanczosSetStartBlock(EPS eps, Mat X, Mat SX);
/* The operator is a saddle point whose multiplier rows carry no mass (RBE3 spiders): the start
   block is taken in the range of the operator. */
PetscErrorCode EPSBlockLanczosSetSaddlePoint(EPS eps, PetscBool saddle);
/* The shift sigma of the original problem (the EPS sees mu = lambda - sigma): the residuals are
   relative to max(|lambda|, |sigma|). */
PetscErrorCode EPSBlockLanczosSetOriginShift(EPS eps, PetscReal sigma);
PetscErrorCode EPSCreate_BlockLanczos(EPS eps);
