/* The element packets of the model's set-up, grouped by rank: solids, beams, shells, point masses (on the
   node's rank), then the RBE3 constraint rows. Each packet is self-contained: type, property,
   id, position in the mesh order, per node its spider, its model index and its kernel equations,
   and the node coordinates. */
#include "setupimpl.h"

/* The mesh elements and point masses as one list: type, property, id, node CSR, rank. */
typedef struct {
  PetscInt  ntot;
  PetscInt *type, *prop, *id, *ptr, *nodes;
} ElementList;

static PetscErrorCode ElementListCreate(CmsModel model, RootBuild *B, RootPackets *P, ElementList *L)
{
  const CmsMesh *mesh = B->mesh;
  PetscInt       ne = B->ne, q = 0;

  PetscFunctionBeginUser;
  L->ntot = ne + B->npoints;
  PetscCall(PetscMalloc5(L->ntot, &L->type, L->ntot, &L->prop, L->ntot, &L->id, L->ntot + 1, &L->ptr, B->eptr[ne] + B->npoints, &L->nodes));
  PetscCall(PetscArraycpy(L->nodes, B->eind, B->eptr[ne]));
  PetscCall(PetscArraycpy(L->ptr, B->eptr, ne + 1));
  for (PetscInt e = 0; e < mesh->nelems; e++) {
    L->type[e] = mesh->elem_type[e];
    L->prop[e] = mesh->elem_group[e] >= 0 ? mesh->elem_group[e] : model->nmat - 1;
    L->id[e]   = mesh->elem_ids[e];
  }
  for (PetscInt e = 0; e < mesh->nlines; e++) {
    PetscInt k = mesh->nelems + e;
    L->type[k] = CMS_ELEM_BEAM2;
    L->id[k]   = mesh->line_ids[e];
    L->prop[k] = -1;
    for (PetscInt b = 0; b < model->nbeamgroups; b++) {
      PetscBool same;
      PetscCall(PetscStrcmp(model->beamgroups[b].group, mesh->groups[mesh->line_group[e]].name, &same));
      if (same) L->prop[k] = b;
    }
  }
  for (PetscInt e = 0; e < mesh->nshells; e++) {
    PetscInt k = mesh->nelems + mesh->nlines + e;
    L->type[k] = mesh->shell_type[e];
    L->id[k]   = mesh->shell_ids[e];
    L->prop[k] = -1;
    for (PetscInt b = 0; b < model->nshellgroups; b++) {
      PetscBool same;
      PetscCall(PetscStrcmp(model->shellgroups[b].group, mesh->groups[mesh->shell_group[e]].name, &same));
      if (same) L->prop[k] = b;
    }
  }
  for (PetscInt n = 0; n < B->nn; n++)
    if (B->pm_of[n] >= 0) {
      PetscInt k                  = ne + q++;
      L->type[k]                  = CMS_ELEM_POINT;
      L->prop[k]                  = B->pm_of[n];
      L->id[k]                    = B->ids[n];
      L->nodes[B->eptr[ne] + q - 1] = n;
      L->ptr[k + 1]               = L->ptr[k] + 1;
      B->epart[k]                 = B->npart[n];
      P->point_mass += model->pmgroups[B->pm_of[n]].m;
    }
  PetscFunctionReturn(0);
}

/* The sizes of every rank's packets. */
static PetscErrorCode PacketSizes(CmsModel model, RootBuild *B, const ElementList *L, RootPackets *P)
{
  PetscFunctionBeginUser;
  PetscCall(PetscArrayzero(P->type_count, CMS_ELEM_NTYPES));
  for (PetscInt e = 0; e < L->ntot; e++) {
    PetscInt nen = L->ptr[e + 1] - L->ptr[e], kc = CmsElemKernelComp((CmsElemType)L->type[e], B->ncomp[L->nodes[L->ptr[e]]]);
    P->eint[B->epart[e]] += CMS_ELEM_HEAD + 2 * nen + kc * nen;
    P->ereal[B->epart[e]] += 3 * nen;
    P->type_count[L->type[e]]++;
  }
  /* RBE3 constraint rows: (node, multipliers 0-2, 3-5) on the node's rank, (reference node,
     multipliers) on the reference's rank; not counted as mesh elements */
  for (PetscInt s = 0; s < model->nspiders; s++) {
    const CmsGroup *grp = B->sp_grp[s];
    if (model->spiders[s].type != CMS_SPIDER_RBE3) continue;
    for (PetscInt k = 0; k < grp->nnodes; k++) {
      P->eint[B->npart[grp->nodes[k]]] += CMS_ELEM_HEAD + 2 * 3 + 3 * 3;
      P->ereal[B->npart[grp->nodes[k]]] += 9;
    }
    P->eint[B->npart[B->sp_node[s]]] += CMS_ELEM_HEAD + 2 * 2 + 2 * 6;
    P->ereal[B->npart[B->sp_node[s]]] += 6;
  }
  PetscFunctionReturn(0);
}

/* The packet of mesh element e (or point mass) at bi, br. */
static void ElementPacket(RootBuild *B, const ElementList *L, PetscInt e, PetscInt *bi, PetscReal *br)
{
  PetscInt        nen = L->ptr[e + 1] - L->ptr[e];
  PetscInt        kc  = CmsElemKernelComp((CmsElemType)L->type[e], B->ncomp[L->nodes[L->ptr[e]]]);
  const PetscInt *en  = &L->nodes[L->ptr[e]];

  bi[0] = L->type[e];
  bi[1] = L->prop[e];
  bi[2] = L->id[e];
  bi[3] = e; /* the mesh order: solids, lines, shells, then point masses */
  bi[4] = nen;
  bi[5] = kc;
  for (PetscInt a = 0; a < nen; a++) {
    bi[CMS_ELEM_HEAD + a]       = B->dep[en[a]];
    bi[CMS_ELEM_HEAD + nen + a] = B->newidx[en[a]];
    for (PetscInt c = 0; c < kc; c++) bi[CMS_ELEM_HEAD + 2 * nen + a * kc + c] = B->node_eq[en[a] * CMS_MAX_COMP + c];
    for (PetscInt d = 0; d < 3; d++) br[3 * a + d] = B->xyz[3 * en[a] + d];
  }
}

/* The constraint rows of RBE3 spider s at its k-th group node (k < nnodes: the node's 3
   translations and the 6 multipliers, its three component weights in the multiplier slots of the coordinates) or
   at its reference node (k = nnodes: the node's 6 DOFs and the multipliers, the reference point). */
static void Rbe3Packet(CmsModel model, RootBuild *B, PetscInt s, PetscInt k, PetscInt *bi, PetscReal *br)
{
  const CmsSpider *sp  = &model->spiders[s];
  const CmsGroup  *grp = B->sp_grp[s];
  PetscBool        ref = (PetscBool)(k == grp->nnodes);
  PetscInt         n = ref ? B->sp_node[s] : grp->nodes[k], nen = ref ? 2 : 3, kc = ref ? 6 : 3;

  bi[0] = CMS_ELEM_RBE3;
  bi[1] = s;
  bi[2] = B->ids[n];
  bi[3] = -1;
  bi[4] = nen;
  bi[5] = kc;
  for (PetscInt a = 0; a < nen; a++) {
    bi[CMS_ELEM_HEAD + a]       = -1;
    bi[CMS_ELEM_HEAD + nen + a] = a ? -1 : B->newidx[n];
  }
  for (PetscInt c = 0; c < kc; c++) bi[CMS_ELEM_HEAD + 2 * nen + c] = B->node_eq[n * CMS_MAX_COMP + c];
  for (PetscInt c = 0; c < 6; c++) bi[CMS_ELEM_HEAD + 2 * nen + kc + c] = sp->lag_eq + c;
  for (PetscInt d = 0; d < 3 * nen; d++) br[d] = 0;
  for (PetscInt d = 0; d < 3; d++) br[d] = B->xyz[3 * n + d];
  if (!ref)
    for (PetscInt c = 0; c < 3; c++) br[3 + c] = B->rbe3_w[s][3 * k + c]; /* the node's component weights */
  else
    for (PetscInt d = 0; d < 3; d++) br[3 + d] = sp->x[d];
}

PetscErrorCode ElementPackets(CmsModel model, RootBuild *B, RootPackets *P)
{
  ElementList L;
  PetscInt    ni = 0, nr = 0, *ioff, *roff;

  PetscFunctionBeginUser;
  PetscCall(ElementListCreate(model, B, P, &L));
  PetscCall(PacketSizes(model, B, &L, P));
  PetscCall(PetscMalloc2(B->size, &ioff, B->size, &roff));
  for (PetscMPIInt r = 0; r < B->size; r++) {
    ioff[r] = ni;
    roff[r] = nr;
    ni += P->eint[r];
    nr += P->ereal[r];
  }
  PetscCall(PetscMalloc2(ni, &P->elem_buf_i, nr, &P->elem_buf_r));
  for (PetscInt e = 0; e < L.ntot; e++) {
    PetscInt r = B->epart[e], nen = L.ptr[e + 1] - L.ptr[e];
    PetscInt kc = CmsElemKernelComp((CmsElemType)L.type[e], B->ncomp[L.nodes[L.ptr[e]]]);
    ElementPacket(B, &L, e, &P->elem_buf_i[ioff[r]], &P->elem_buf_r[roff[r]]);
    ioff[r] += CMS_ELEM_HEAD + 2 * nen + kc * nen;
    roff[r] += 3 * nen;
  }
  for (PetscInt s = 0; s < model->nspiders; s++) {
    if (model->spiders[s].type != CMS_SPIDER_RBE3) continue;
    for (PetscInt k = 0; k <= B->sp_grp[s]->nnodes; k++) {
      PetscBool ref = (PetscBool)(k == B->sp_grp[s]->nnodes);
      PetscInt  n = ref ? B->sp_node[s] : B->sp_grp[s]->nodes[k], r = B->npart[n], nen = ref ? 2 : 3, kc = ref ? 6 : 3;
      Rbe3Packet(model, B, s, k, &P->elem_buf_i[ioff[r]], &P->elem_buf_r[roff[r]]);
      ioff[r] += CMS_ELEM_HEAD + 2 * nen + kc * nen;
      roff[r] += 3 * nen;
    }
  }
  PetscCall(PetscFree2(ioff, roff));
  PetscCall(PetscFree5(L.type, L.prop, L.id, L.ptr, L.nodes));
  PetscFunctionReturn(0);
}

PetscErrorCode RootPacketsDestroy(RootPackets *P)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree4(P->nint, P->nreal, P->eint, P->ereal));
  PetscCall(PetscFree2(P->node_buf_i, P->node_buf_r));
  PetscCall(PetscFree2(P->elem_buf_i, P->elem_buf_r));
  PetscCall(PetscFree2(P->node_count, P->eq_count));
  PetscFunctionReturn(0);
}
