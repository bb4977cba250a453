/* The interior block A_ii and the interior-boundary columns A_ib of an AIJ matrix, in one pass
   over its local rows. MatCreateSubMatrix is general (any row and column sets, gathers the column
   set on every rank) and takes about 60 ms per call on the benchmark part on 2 ranks, and on one
   rank it sorts every row again (0.12 s for K and M); here the rows and columns of A_ii are the
   same set, so one new numbering, sent to the ghost columns by one PetscSF broadcast, builds both
   CSR blocks directly (MatCreateMPIAIJWithSplitArrays, MatCreateSeqAIJWithArrays). */
#include "flexcms.h"
#include <petscsf.h>

/* The ordering anchors of A (vertex_order.c) on the interior rows ii[0..ni) in A_ii's numbering:
   an anchor row is a local row (newcol, m rows from rstart) or, as it couples with the row it
   anchors, a ghost column (ghostcol over garray); one outside the interior becomes -1. *sub:
   2 ni values, or NULL if A has no anchors. */
static PetscErrorCode SubAnchors(Mat A, PetscInt ni, const PetscInt ii[], PetscInt rstart, PetscInt m, const PetscInt newcol[], PetscInt nghost, const PetscInt garray[], const PetscInt ghostcol[], PetscInt **sub)
{
  const PetscInt *anc;

  PetscFunctionBeginUser;
  *sub = NULL;
  PetscCall(CmsMatGetOrderingAnchors(A, &anc));
  if (!anc) PetscFunctionReturn(0);
  PetscCall(PetscMalloc1(2 * ni + 1, sub));
  for (PetscInt k = 0; k < ni; k++)
    for (PetscInt t = 0; t < 2; t++) {
      PetscInt a = anc[2 * (ii[k] - rstart) + t], c = -1, loc = -1;
      if (a >= rstart && a < rstart + m) c = newcol[a - rstart];
      else if (a >= 0 && nghost) {
        PetscCall(PetscFindInt(a, nghost, garray, &loc));
        if (loc >= 0) c = ghostcol[loc];
      }
      (*sub)[2 * k + t] = c >= 0 ? c : -1;
    }
  PetscFunctionReturn(0);
}

/* is_i, is_b: complementary sets of this rank's rows (global indices, sorted). *Aii: the AIJ
   block (rows and columns is_i, numbered in order), with A's ordering anchors if it has any;
   *Bib (optional): the dense block A(is_i, is_b), boundary columns in the global order of is_b. */
PetscErrorCode CmsMatSplitInterior(Mat A, IS is_i, IS is_b, Mat *Aii, Mat *Bib)
{
  MPI_Comm           comm = PetscObjectComm((PetscObject)A);
  Mat                Ad, Ao;
  const PetscInt    *garray, *ia, *ja, *ib = NULL, *jb = NULL, *ii, *bb;
  const PetscScalar *va, *vb = NULL;
  PetscInt           m, rstart, ni, nb, nb_glob, istart = 0, bstart = 0, nghost, nd = 0, no = 0;
  PetscInt          *newcol, *ghostcol; /* per local row / ghost column: >= 0 interior (new global index), < 0: -(boundary column + 1) */
  PetscBool          ismpi, isseq, done;
  PetscSF            sf;
  PetscLayout        cmap;
  PetscInt          *di, *dj, *oi, *oj, *sub;
  PetscScalar       *da, *oa;

  PetscFunctionBeginUser;
  PetscCall(PetscObjectTypeCompare((PetscObject)A, MATMPIAIJ, &ismpi));
  PetscCall(PetscObjectTypeCompare((PetscObject)A, MATSEQAIJ, &isseq));
  PetscCheck(ismpi || isseq, comm, PETSC_ERR_SUP, "CmsMatSplitInterior: an AIJ matrix is expected");
  PetscCall(MatGetOwnershipRange(A, &rstart, NULL));
  PetscCall(MatGetLocalSize(A, &m, NULL));
  PetscCall(ISGetLocalSize(is_i, &ni));
  PetscCall(ISGetLocalSize(is_b, &nb));
  PetscCheck(ni + nb == m, comm, PETSC_ERR_ARG_SIZ, "interior (%" PetscInt_FMT ") and boundary (%" PetscInt_FMT ") rows do not cover the %" PetscInt_FMT " local rows", ni, nb, m);
  PetscCall(CmsExclusiveScan(comm, ni, &istart));
  PetscCall(CmsExclusiveScan(comm, nb, &bstart));
  PetscCall(ISGetSize(is_b, &nb_glob));
  if (ismpi) {
    PetscCall(MatMPIAIJGetSeqAIJ(A, &Ad, &Ao, &garray));
    PetscCall(MatGetSize(Ao, NULL, &nghost));
  } else { /* one rank: the whole matrix is the "diagonal" block, no ghost columns */
    Ad     = A;
    Ao     = NULL;
    garray = NULL;
    nghost = 0;
  }

  /* the new column of every local row and of every ghost column */
  PetscCall(PetscMalloc2(m, &newcol, nghost, &ghostcol));
  PetscCall(ISGetIndices(is_i, &ii));
  PetscCall(ISGetIndices(is_b, &bb));
  for (PetscInt k = 0; k < ni; k++) newcol[ii[k] - rstart] = istart + k;
  for (PetscInt k = 0; k < nb; k++) newcol[bb[k] - rstart] = -(bstart + k + 1);
  if (Ao) {
    PetscCall(MatGetLayouts(A, NULL, &cmap));
    PetscCall(PetscSFCreate(comm, &sf));
    PetscCall(PetscSFSetGraphLayout(sf, cmap, nghost, NULL, PETSC_COPY_VALUES, garray));
    PetscCall(PetscSFBcastBegin(sf, MPIU_INT, newcol, ghostcol, MPI_REPLACE));
    PetscCall(PetscSFBcastEnd(sf, MPIU_INT, newcol, ghostcol, MPI_REPLACE));
    PetscCall(PetscSFDestroy(&sf));
  }

  PetscCall(MatGetRowIJ(Ad, 0, PETSC_FALSE, PETSC_FALSE, &m, &ia, &ja, &done));
  PetscCheck(done, comm, PETSC_ERR_SUP, "no CSR access to the diagonal block");
  PetscCall(MatSeqAIJGetArrayRead(Ad, &va));
  if (Ao) {
    PetscCall(MatGetRowIJ(Ao, 0, PETSC_FALSE, PETSC_FALSE, &m, &ib, &jb, &done));
    PetscCheck(done, comm, PETSC_ERR_SUP, "no CSR access to the off-diagonal block");
    PetscCall(MatSeqAIJGetArrayRead(Ao, &vb));
  }
  for (PetscInt k = 0; k < ni; k++) {
    PetscInt r = ii[k] - rstart;
    for (PetscInt q = ia[r]; q < ia[r + 1]; q++) nd += newcol[ja[q]] >= 0;
    if (Ao)
      for (PetscInt q = ib[r]; q < ib[r + 1]; q++) no += ghostcol[jb[q]] >= 0;
  }
  PetscCall(PetscMalloc1(ni + 1, &di));
  PetscCall(PetscMalloc1(PetscMax(nd, 1), &dj));
  PetscCall(PetscMalloc1(PetscMax(nd, 1), &da));
  PetscCall(PetscMalloc1(ni + 1, &oi));
  PetscCall(PetscMalloc1(PetscMax(no, 1), &oj));
  PetscCall(PetscMalloc1(PetscMax(no, 1), &oa));
  if (Bib) PetscCall(MatCreateDense(comm, ni, PETSC_DECIDE, PETSC_DETERMINE, nb_glob, NULL, Bib));
  {
    PetscScalar *b = NULL;
    PetscInt     ldb = 0;

    if (Bib) {
      PetscCall(MatDenseGetLDA(*Bib, &ldb));
      PetscCall(MatDenseGetArrayWrite(*Bib, &b));
      PetscCall(PetscArrayzero(b, ldb * nb_glob));
    }
    di[0] = oi[0] = nd = no = 0;
    for (PetscInt k = 0; k < ni; k++) {
      PetscInt r = ii[k] - rstart;
      /* the diagonal block keeps its order (the new numbering is monotone); the off-diagonal
         columns, global, stay sorted because garray is */
      for (PetscInt q = ia[r]; q < ia[r + 1]; q++) {
        PetscInt c = newcol[ja[q]];
        if (c >= 0) {
          dj[nd]   = c - istart;
          da[nd++] = va[q];
        } else if (b) b[k + (-c - 1) * ldb] = va[q];
      }
      for (PetscInt q = Ao ? ib[r] : 0; q < (Ao ? ib[r + 1] : 0); q++) {
        PetscInt c = ghostcol[jb[q]];
        if (c >= 0) {
          oj[no]   = c;
          oa[no++] = vb[q];
        } else if (b) b[k + (-c - 1) * ldb] = vb[q];
      }
      di[k + 1] = nd;
      oi[k + 1] = no;
    }
    if (Bib) {
      PetscCall(MatDenseRestoreArrayWrite(*Bib, &b));
      PetscCall(MatAssemblyBegin(*Bib, MAT_FINAL_ASSEMBLY));
      PetscCall(MatAssemblyEnd(*Bib, MAT_FINAL_ASSEMBLY));
    }
  }
  PetscCall(MatSeqAIJRestoreArrayRead(Ad, &va));
  PetscCall(MatRestoreRowIJ(Ad, 0, PETSC_FALSE, PETSC_FALSE, &m, &ia, &ja, &done));
  if (Ao) {
    PetscCall(MatSeqAIJRestoreArrayRead(Ao, &vb));
    PetscCall(MatRestoreRowIJ(Ao, 0, PETSC_FALSE, PETSC_FALSE, &m, &ib, &jb, &done));
  }
  PetscCall(MatGetLocalSize(A, &m, NULL)); /* MatRestoreRowIJ does not keep it */
  PetscCall(SubAnchors(A, ni, ii, rstart, m, newcol, nghost, garray, ghostcol, &sub));
  PetscCall(ISRestoreIndices(is_i, &ii));
  PetscCall(ISRestoreIndices(is_b, &bb));
  PetscCall(PetscFree2(newcol, ghostcol));

  /* the matrix uses the arrays in place and frees them */
  PetscCall(CmsMatCreateOnArrays(comm, ni, PETSC_DETERMINE, di, dj, da, oi, oj, oa, Aii));
  if (sub) PetscCall(CmsMatSetOrderingAnchors(*Aii, sub));
  PetscCall(PetscFree(sub));
  PetscFunctionReturn(0);
}
