/* The set-up of the model on the mesh rank: the mesh read, the spiders, point masses, supports
   and interfaces applied, the elements partitioned (METIS), nodes and equations numbered, and
   self-contained packets built for every rank (src/model/distribute.c sends them). */
#include "setupimpl.h"
#include <petscblaslapack.h>

/* Group index of the mesh by name, with a clear error for a missing one. */
static PetscErrorCode FindGroup(CmsModel model, const CmsMesh *mesh, const char name[], const char what[], PetscInt *g)
{
  PetscFunctionBeginUser;
  PetscCall(CmsMeshFindGroup(mesh, name, g));
  PetscCheck(*g >= 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s group \"%s\" is not a physical group of mesh %s", what, name, model->mesh_path);
  PetscFunctionReturn(0);
}

/* The spider whose group is name, or -1. */
static PetscErrorCode SpiderOfGroup(CmsModel model, const char name[], PetscInt *s)
{
  PetscFunctionBeginUser;
  *s = -1;
  for (PetscInt t = 0; t < model->nspiders; t++) {
    PetscBool same;
    PetscCall(PetscStrcmp(model->spiders[t].group, name, &same));
    if (same) *s = t;
  }
  PetscFunctionReturn(0);
}

/* The materials the elements use, and a line element in every beam group. */
static PetscErrorCode CheckParts(CmsModel model, const CmsMesh *mesh)
{
  PetscInt *mat_used;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(model->nmat, &mat_used));
  for (PetscInt e = 0; e < mesh->nelems; e++) mat_used[mesh->elem_group[e] >= 0 ? mesh->elem_group[e] : model->nmat - 1]++;
  for (PetscInt e = 0; e < mesh->nlines; e++) mat_used[mesh->line_group[e]]++;
  for (PetscInt e = 0; e < mesh->nshells; e++) mat_used[mesh->shell_group[e]]++;
  PetscCall(CmsMaterialsCheckUsed(model, mat_used));
  PetscCall(PetscFree(mat_used));
  for (PetscInt b = 0; b < model->nbeamgroups; b++) {
    PetscInt g, nl = 0;
    PetscCall(FindGroup(model, mesh, model->beamgroups[b].group, "-beams", &g));
    for (PetscInt e = 0; e < mesh->nlines; e++)
      if (mesh->line_group[e] == g) nl++;
    PetscCheck(nl > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-beams group \"%s\" has no 2-node line elements", model->beamgroups[b].group);
  }
  PetscFunctionReturn(0);
}

/* The nodes: the mesh's, then one new node per spider without -spider_<group>_node. */
static PetscErrorCode NodesCreate(CmsModel model, RootBuild *B)
{
  const CmsMesh *mesh = B->mesh;
  PetscInt       nsp  = model->nspiders;

  PetscFunctionBeginUser;
  B->nn0 = B->nn = mesh->nnodes;
  for (PetscInt n = 0; n < B->nn0; n++) B->max_id = PetscMax(B->max_id, mesh->node_ids[n]);
  PetscCall(PetscMalloc2(PetscMax(nsp, 1), &B->sp_node, PetscMax(nsp, 1), &B->sp_grp));
  for (PetscInt s = 0; s < nsp; s++) {
    if (model->spiders[s].mesh_node >= 0) {
      B->sp_node[s] = -1;
      for (PetscInt n = 0; n < B->nn0; n++)
        if (mesh->node_ids[n] == model->spiders[s].mesh_node) B->sp_node[s] = n;
      PetscCheck(B->sp_node[s] >= 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spider \"%s\": -spider_%s_node %" PetscInt_FMT " is not a node of the model", model->spiders[s].group, model->spiders[s].group, model->spiders[s].mesh_node);
    } else B->sp_node[s] = B->nn++;
  }
  PetscCall(PetscMalloc7(B->nn, &B->ids, 3 * B->nn, &B->xyz, B->nn, &B->ncomp, B->nn, &B->dep, B->nn, &B->attach, B->nn, &B->fixmask, B->nn, &B->iface));
  PetscCall(PetscMalloc3(B->nn, &B->pm_of, B->nn, &B->in_sp, B->nn, &B->keep));
  PetscCall(PetscCalloc1(PetscMax(nsp, 1), &B->rbe3_w));
  for (PetscInt n = 0; n < B->nn; n++) {
    B->ncomp[n]   = 3;
    B->dep[n]     = -1;
    B->in_sp[n]   = -1;
    B->attach[n]  = -1;
    B->pm_of[n]   = -1;
    B->keep[n]    = 0;
    B->fixmask[n] = 0;
    B->iface[n]   = PETSC_FALSE;
    if (n < B->nn0) {
      B->ids[n] = mesh->node_ids[n];
      for (PetscInt d = 0; d < 3; d++) B->xyz[3 * n + d] = mesh->coords[3 * n + d];
    }
  }
  for (PetscInt e = 0; e < 2 * mesh->nlines; e++) B->ncomp[mesh->line_nodes[e]] = 6;
  for (PetscInt e = 0; e < 4 * mesh->nshells; e++)
    if (mesh->shell_nodes[e] >= 0) B->ncomp[mesh->shell_nodes[e]] = 6;
  PetscFunctionReturn(0);
}

/* RBE3 weights from weight groups (CMS_RBE3_GROUPS), per node and translation component
   (w[3 k + c]): every node of a weight group adds the group's weight to the group's components;
   each weight group lies in the spider's group and covers its nodes together with the others.
   pos: position of a mesh node in grp. */
static PetscErrorCode Rbe3GroupWeights(CmsModel model, const CmsMesh *mesh, PetscInt s, const CmsGroup *grp, const PetscInt in_sp[], const PetscInt pos[], PetscReal w[])
{
  const CmsSpider *sp = &model->spiders[s];
  PetscBool       *covered;
  PetscInt         missing = -1;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(PetscMax(grp->nnodes, 1), &covered));
  for (PetscInt q = 0; q < model->nrbe3w; q++) {
    const CmsRbe3WeightGroup *wg = &model->rbe3w[q];
    PetscInt                  g, outside = -1;
    if (wg->spider != s) continue;
    PetscCall(CmsMeshFindGroup(mesh, wg->group, &g));
    if (g < 0) PetscCall(PetscFree(covered));
    PetscCheck(g >= 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-spider_%s_weights: weight group \"%s\" is not a physical group of mesh %s", sp->group, wg->group, model->mesh_path);
    for (PetscInt k = 0; k < mesh->groups[g].nnodes; k++) {
      PetscInt n = mesh->groups[g].nodes[k];
      if (in_sp[n] != s) {
        outside = n;
        break;
      }
      for (PetscInt c = 0; c < 3; c++)
        if (wg->mask & (1 << c)) w[3 * pos[n] + c] += wg->w;
      covered[pos[n]] = PETSC_TRUE;
    }
    if (outside >= 0) PetscCall(PetscFree(covered));
    PetscCheck(outside < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-spider_%s_weights: node %" PetscInt_FMT " of weight group \"%s\" is not in the spider's group \"%s\"", sp->group, outside < 0 ? 0 : mesh->node_ids[outside], wg->group, sp->group);
  }
  for (PetscInt k = 0; k < grp->nnodes && missing < 0; k++)
    if (!covered[k]) missing = grp->nodes[k];
  PetscCall(PetscFree(covered));
  PetscCheck(missing < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-spider_%s_weights: node %" PetscInt_FMT " of the spider's group is in none of its weight groups", sp->group, missing < 0 ? 0 : mesh->node_ids[missing]);
  PetscFunctionReturn(0);
}

/* RBE3 weights of the group's nodes (in group order) per translation component, w[3 k + c]: 1
   each, the weight groups' sums, or the tributary area: every solid element face and every shell
   element whose nodes are all in the group shares its (flat, corner-node) area equally among its
   nodes. */
static PetscErrorCode Rbe3Weights(CmsModel model, const CmsMesh *mesh, PetscInt s, const CmsGroup *grp, const PetscInt in_sp[], PetscReal w[])
{
  const CmsSpider *sp = &model->spiders[s];
  PetscInt        *pos;
  PetscReal        tot = 0;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < 3 * grp->nnodes; k++) w[k] = sp->weights == CMS_RBE3_UNIFORM ? 1.0 : 0.0;
  if (sp->weights == CMS_RBE3_UNIFORM) PetscFunctionReturn(0);
  PetscCall(PetscMalloc1(mesh->nnodes, &pos));
  for (PetscInt k = 0; k < grp->nnodes; k++) pos[grp->nodes[k]] = k;
  if (sp->weights == CMS_RBE3_GROUPS) {
    PetscErrorCode ierr = Rbe3GroupWeights(model, mesh, s, grp, in_sp, pos, w);
    PetscCall(PetscFree(pos));
    PetscCall(ierr);
    PetscFunctionReturn(0);
  }
  for (PetscInt e = 0; e < mesh->nelems; e++) {
    const PetscInt *en = &mesh->elem_nodes[mesh->elem_ptr[e]];
    PetscInt        nf, nc[6], nfn[6], fn[6][8];
    PetscCall(CmsElemFaces(mesh->elem_type[e], &nf, nc, nfn, fn));
    for (PetscInt f = 0; f < nf; f++) {
      PetscBool        in = PETSC_TRUE;
      PetscReal        a[3], b[3], area;
      const PetscReal *x0, *x1, *x2, *x3;
      for (PetscInt k = 0; k < nfn[f] && in; k++) in = (PetscBool)(in_sp[en[fn[f][k]]] == s);
      if (!in) continue;
      x0 = &mesh->coords[3 * en[fn[f][0]]];
      x1 = &mesh->coords[3 * en[fn[f][1]]];
      x2 = &mesh->coords[3 * en[fn[f][2]]];
      x3 = nc[f] == 4 ? &mesh->coords[3 * en[fn[f][3]]] : x0;
      for (PetscInt d = 0; d < 3; d++) { /* triangle: (x1-x0) x (x2-x0); quad: the diagonals (x2-x0) x (x3-x1) */
        a[d] = nc[f] == 4 ? x2[d] - x0[d] : x1[d] - x0[d];
        b[d] = nc[f] == 4 ? x3[d] - x1[d] : x2[d] - x0[d];
      }
      area = 0.5 * PetscSqrtReal(PetscSqr(a[1] * b[2] - a[2] * b[1]) + PetscSqr(a[2] * b[0] - a[0] * b[2]) + PetscSqr(a[0] * b[1] - a[1] * b[0]));
      for (PetscInt k = 0; k < nfn[f]; k++) w[pos[en[fn[f][k]]]] += area / nfn[f];
    }
  }
  for (PetscInt e = 0; e < mesh->nshells; e++) { /* a shell element whose nodes are all in the group: its area */
    const PetscInt *en  = &mesh->shell_nodes[4 * e];
    PetscInt        nen = mesh->shell_type[e] == CMS_ELEM_TRI3 ? 3 : 4;
    PetscBool       in  = PETSC_TRUE;
    PetscReal       x[12], area;
    for (PetscInt k = 0; k < nen && in; k++) in = (PetscBool)(in_sp[en[k]] == s);
    if (!in) continue;
    for (PetscInt k = 0; k < nen; k++)
      for (PetscInt d = 0; d < 3; d++) x[3 * k + d] = mesh->coords[3 * en[k] + d];
    PetscCall(CmsElemShellFrame(mesh->shell_type[e], x, NULL, NULL, &area, NULL));
    for (PetscInt k = 0; k < nen; k++) w[pos[en[k]]] += area / nen;
  }
  PetscCall(PetscFree(pos));
  for (PetscInt k = 0; k < grp->nnodes; k++) tot += w[k];
  PetscCheck(tot > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "RBE3 spider \"%s\": no solid element face and no shell element lies in the group, so tributary-area weights are undefined; use -spider_%s_weights uniform", sp->group, sp->group);
  for (PetscInt k = grp->nnodes - 1; k >= 0; k--) w[3 * k] = w[3 * k + 1] = w[3 * k + 2] = w[k]; /* the area for every component */
  PetscFunctionReturn(0);
}

/* An RBE3 spider's weighted least-squares fit about its reference point (default: the weighted
   centroid, so that the translation is the weighted average), and the scale of its constraint
   rows: of the order of the stiffness entries, E_max times the patch radius. c: the plain
   centroid of the group, replaced by the weighted one where that is the reference. */
static PetscErrorCode SpiderRbe3(CmsModel model, RootBuild *B, PetscInt s, const CmsGroup *grp, PetscReal c[3])
{
  const CmsMesh *mesh = B->mesh;
  CmsSpider     *sp   = &model->spiders[s];
  PetscReal     *xg, radius, cw[3] = {0, 0, 0};

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(3 * grp->nnodes, &B->rbe3_w[s]));
  PetscCall(PetscMalloc1(3 * grp->nnodes, &xg));
  PetscCall(Rbe3Weights(model, mesh, s, grp, B->in_sp, B->rbe3_w[s]));
  for (PetscInt k = 0; k < grp->nnodes; k++)
    for (PetscInt d = 0; d < 3; d++) xg[3 * k + d] = mesh->coords[3 * grp->nodes[k] + d];
  for (PetscInt k = 0; k < grp->nnodes; k++)
    for (PetscInt d = 0; d < 3; d++) cw[d] += B->rbe3_w[s][3 * k + d] * xg[3 * k + d];
  if (B->sp_node[s] >= B->nn0 && !sp->has_point) { /* the weighted centroid, per component */
    for (PetscInt d = 0; d < 3; d++) {
      PetscReal ws = 0;
      for (PetscInt k = 0; k < grp->nnodes; k++) ws += B->rbe3_w[s][3 * k + d];
      c[d] = ws > 0 ? cw[d] / ws : c[d];
    }
  }
  {
    const PetscReal *xs   = B->sp_node[s] >= B->nn0 ? (sp->has_point ? sp->x : c) : &mesh->coords[3 * B->sp_node[s]];
    PetscErrorCode   ierr = CmsElemRbe3FitComponents(grp->nnodes, xg, B->rbe3_w[s], xs, sp->group, sp->Ainv, &sp->wsum, &radius);
    PetscCall(PetscFree(xg));
    PetscCall(ierr);
  }
  sp->lag_scale = 0;
  for (PetscInt m = 0; m < model->nmat; m++) sp->lag_scale = PetscMax(sp->lag_scale, model->mat[m].E);
  sp->lag_scale *= radius;
  PetscFunctionReturn(0);
}

/* RBE2: the dependents must determine all three rotations of the spider node: some dependent has
   rotations itself (a beam node), or the translational ones are not all on one line through the
   spider point (RBE3: checked by its fit). */
static PetscErrorCode SpiderRotationsDetermined(CmsModel model, RootBuild *B, PetscInt s, const CmsGroup *grp)
{
  const CmsSpider *sp      = &model->spiders[s];
  PetscBool        rot_dep = (PetscBool)(sp->type == CMS_SPIDER_RBE3);
  PetscReal        J[9]    = {0}, w[3], work[16];
  PetscBLASInt     three = 3, lwork = 16, info;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < grp->nnodes; k++) rot_dep = (PetscBool)(rot_dep || B->ncomp[grp->nodes[k]] == 6);
  if (rot_dep) PetscFunctionReturn(0);
  for (PetscInt k = 0; k < grp->nnodes; k++) {
    const PetscReal *xn   = &B->mesh->coords[3 * grp->nodes[k]];
    PetscReal        r[3] = {xn[0] - sp->x[0], xn[1] - sp->x[1], xn[2] - sp->x[2]}, rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt j = 0; j < 3; j++) J[3 * i + j] += (i == j ? rr : 0) - r[i] * r[j];
  }
  LAPACKsyev_("N", "U", &three, J, &three, w, work, &lwork, &info);
  PetscCheck(!info && w[0] > 1e-10 * w[2] && w[2] > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spider \"%s\": its %" PetscInt_FMT " node(s) are collinear with the spider point, so a rotation of the spider is not determined; use a group that spans a surface, or move the point (-spider_%s_point)", sp->group, grp->nnodes, sp->group);
  PetscFunctionReturn(0);
}

/* The spiders: their groups' nodes as dependents (RBE2) or as the nodes of the weighted average
   (RBE3), the position and id of the independent node. */
static PetscErrorCode Spiders(CmsModel model, RootBuild *B)
{
  const CmsMesh *mesh = B->mesh;
  PetscInt       nsp  = model->nspiders;

  PetscFunctionBeginUser;
  for (PetscInt s = 0; s < nsp; s++) {
    CmsSpider      *sp = &model->spiders[s];
    PetscInt        g;
    const CmsGroup *grp;
    PetscReal       c[3] = {0, 0, 0};

    PetscCall(FindGroup(model, mesh, sp->group, "-spider", &g));
    grp = B->sp_grp[s] = &mesh->groups[g];
    PetscCheck(grp->nnodes > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spider group \"%s\" has no node of the model", sp->group);
    for (PetscInt k = 0; k < grp->nnodes; k++) {
      PetscInt n = grp->nodes[k];
      PetscCheck(B->in_sp[n] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spiders \"%s\" and \"%s\" overlap: node %" PetscInt_FMT " is in both groups", model->spiders[B->in_sp[n]].group, sp->group, mesh->node_ids[n]);
      PetscCheck(n != B->sp_node[s], PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spider \"%s\": its independent node %" PetscInt_FMT " is in its own group", sp->group, mesh->node_ids[n]);
      B->in_sp[n] = s;
      if (sp->type == CMS_SPIDER_RBE2) B->dep[n] = s;
      for (PetscInt d = 0; d < 3; d++) c[d] += mesh->coords[3 * n + d] / grp->nnodes;
    }
    sp->ndep   = grp->nnodes;
    sp->lag_eq = -1;
    if (sp->type == CMS_SPIDER_RBE3) PetscCall(SpiderRbe3(model, B, s, grp, c));
    if (B->sp_node[s] >= B->nn0) {
      if (!sp->has_point)
        for (PetscInt d = 0; d < 3; d++) sp->x[d] = c[d];
      B->ids[B->sp_node[s]] = B->max_id + 1 + s;
      for (PetscInt d = 0; d < 3; d++) B->xyz[3 * B->sp_node[s] + d] = sp->x[d];
    } else
      for (PetscInt d = 0; d < 3; d++) sp->x[d] = mesh->coords[3 * B->sp_node[s] + d];
    PetscCall(SpiderRotationsDetermined(model, B, s, grp));
    sp->node_id              = B->ids[B->sp_node[s]];
    B->ncomp[B->sp_node[s]]  = 6;
    B->attach[B->sp_node[s]] = s;
  }
  for (PetscInt s = 0; s < nsp; s++) PetscCheck(B->dep[B->sp_node[s]] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spider \"%s\": its independent node depends on spider \"%s\" (chained spiders are not supported)", model->spiders[s].group, model->spiders[B->dep[B->sp_node[s]]].group);
  PetscFunctionReturn(0);
}

/* Point masses on the nodes of their groups (a group carrying a spider: on the spider's node). */
static PetscErrorCode PointMasses(CmsModel model, RootBuild *B)
{
  const CmsMesh *mesh = B->mesh;

  PetscFunctionBeginUser;
  for (PetscInt q = 0; q < model->npmgroups; q++) {
    PetscInt        g, s;
    PetscBool       inertia = PETSC_FALSE, offset = PETSC_FALSE;
    const CmsGroup *grp;

    PetscCall(FindGroup(model, mesh, model->pmgroups[q].group, "-pointmass", &g));
    for (PetscInt k = 0; k < 9; k++) inertia = (PetscBool)(inertia || model->pmgroups[q].inertia[k] != 0);
    for (PetscInt k = 0; k < 3; k++) offset = (PetscBool)(offset || model->pmgroups[q].offset[k] != 0);
    PetscCall(SpiderOfGroup(model, model->pmgroups[q].group, &s));
    if (s >= 0) {
      PetscCheck(B->pm_of[B->sp_node[s]] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "node %" PetscInt_FMT " has two point masses", B->ids[B->sp_node[s]]);
      B->pm_of[B->sp_node[s]] = q;
      B->npoints++;
      continue;
    }
    grp = &mesh->groups[g];
    PetscCheck(grp->nnodes > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "point-mass group \"%s\" has no node of the model", model->pmgroups[q].group);
    for (PetscInt k = 0; k < grp->nnodes; k++) {
      PetscInt n = grp->nodes[k];
      PetscCheck(B->pm_of[n] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "node %" PetscInt_FMT " has two point masses", B->ids[n]);
      PetscCheck(!inertia || B->ncomp[n] == 6, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "point-mass group \"%s\": node %" PetscInt_FMT " has no rotational DOF for the inertia (put the mass on a beam or spider node)", model->pmgroups[q].group, B->ids[n]);
      PetscCheck(!offset || B->ncomp[n] == 6, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "point-mass group \"%s\": node %" PetscInt_FMT " has no rotational DOF to carry the offset mass centre (put the mass on a beam, shell or spider node)", model->pmgroups[q].group, B->ids[n]);
      PetscCheck(B->dep[n] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "point-mass group \"%s\": node %" PetscInt_FMT " depends on a spider; put the mass on the spider (-pointmass <spider group>)", model->pmgroups[q].group, B->ids[n]);
      B->pm_of[n] = q;
      B->npoints++;
    }
  }
  PetscFunctionReturn(0);
}

/* Elements (solids, then beams, then shells) to ranks by METIS, spider nodes with their group's first node;
   the new node numbering: by owning rank, inside a rank breadth-first (locality, default) or in
   the input order. */
static PetscErrorCode Partition(CmsModel model, RootBuild *B, RootPackets *P)
{
  const CmsMesh *mesh = B->mesh;
  PetscMPIInt    size = B->size;
  PetscInt       nn   = B->nn;

  PetscFunctionBeginUser;
  B->ne = mesh->nelems + mesh->nlines + mesh->nshells;
  PetscCall(PetscMalloc2(B->ne + 1, &B->eptr, mesh->elem_ptr[mesh->nelems] + 2 * mesh->nlines + 4 * mesh->nshells, &B->eind));
  B->eptr[0] = 0;
  for (PetscInt e = 0; e < mesh->nelems; e++) B->eptr[e + 1] = mesh->elem_ptr[e + 1];
  PetscCall(PetscArraycpy(B->eind, mesh->elem_nodes, mesh->elem_ptr[mesh->nelems]));
  for (PetscInt e = 0; e < mesh->nlines; e++) {
    PetscInt k             = mesh->nelems + e;
    B->eptr[k + 1]         = B->eptr[k] + 2;
    B->eind[B->eptr[k]]     = mesh->line_nodes[2 * e];
    B->eind[B->eptr[k] + 1] = mesh->line_nodes[2 * e + 1];
  }
  for (PetscInt e = 0; e < mesh->nshells; e++) {
    PetscInt k = mesh->nelems + mesh->nlines + e, nen = mesh->shell_type[e] == CMS_ELEM_TRI3 ? 3 : 4;
    B->eptr[k + 1] = B->eptr[k] + nen;
    for (PetscInt a = 0; a < nen; a++) B->eind[B->eptr[k] + a] = mesh->shell_nodes[4 * e + a];
  }
  PetscCall(PetscMalloc2(B->ne + B->npoints, &B->epart, nn, &B->npart));
  PetscCall(CmsMeshPartition(B->ne, B->eptr, B->eind, B->nn0, size, B->epart, B->npart));
  for (PetscInt s = 0; s < model->nspiders; s++)
    if (B->sp_node[s] >= B->nn0) B->npart[B->sp_node[s]] = B->npart[B->sp_grp[s]->nodes[0]];
  PetscCall(PetscMalloc3(nn, &B->newidx, nn, &B->order, (size_t)nn * CMS_MAX_COMP, &B->node_eq));
  PetscCall(PetscCalloc2(size, &P->node_count, size, &P->eq_count));
  if (model->node_order_bfs) PetscCall(CmsMeshLocalityOrder(B->ne, B->eptr, B->eind, B->nn0, nn, B->npart, size, B->newidx));
  else {
    PetscInt *pos;
    PetscCall(PetscCalloc1(size + 1, &pos));
    for (PetscInt n = 0; n < nn; n++) pos[B->npart[n] + 1]++;
    for (PetscMPIInt r = 0; r < size; r++) pos[r + 1] += pos[r];
    for (PetscInt n = 0; n < nn; n++) B->newidx[n] = pos[B->npart[n]]++;
    PetscCall(PetscFree(pos));
  }
  for (PetscInt n = 0; n < nn; n++) {
    B->order[B->newidx[n]] = n;
    P->node_count[B->npart[n]]++;
  }
  PetscFunctionReturn(0);
}

/* Supports (-fix) and interfaces (-interface) on the nodes: a group carrying a spider means the
   spider's node. */
static PetscErrorCode SupportsAndInterfaces(CmsModel model, RootBuild *B)
{
  const CmsMesh *mesh = B->mesh;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < model->nsupports + model->ninterfaces; i++) {
    PetscBool       is_fix = (PetscBool)(i < model->nsupports);
    const char     *name   = is_fix ? model->supports[i].group : model->interfaces[i - model->nsupports];
    const char     *what   = is_fix ? "-fix" : "-interface";
    PetscInt        g, s, nfixed_iface = 0;
    const CmsGroup *grp;

    PetscCall(FindGroup(model, mesh, name, what, &g));
    PetscCall(SpiderOfGroup(model, name, &s));
    if (s >= 0) {
      PetscInt n = B->sp_node[s];
      if (is_fix) B->fixmask[n] |= model->supports[i].mask;
      else {
        PetscCheck(!B->fixmask[n], PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-interface group \"%s\": the spider's node has DOFs fixed by -fix: a DOF cannot be both fixed and a boundary DOF", name);
        B->iface[n] = PETSC_TRUE;
      }
      continue;
    }
    grp = &mesh->groups[g];
    PetscCheck(grp->nnodes > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s group \"%s\" has no node of the model", what, name);
    if (is_fix) { /* every requested component must exist on some node of the group */
      PetscInt have = 0;
      for (PetscInt k = 0; k < grp->nnodes; k++) have |= (1 << B->ncomp[grp->nodes[k]]) - 1;
      PetscCheck(model->supports[i].mask == (1 << CMS_MAX_COMP) - 1 || !(model->supports[i].mask & ~have), PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-fix %s: the group's nodes have no rotational DOF (solid nodes have ux, uy, uz only; tie them to a spider to fix rotations, or use beam or shell nodes)", name);
    }
    for (PetscInt k = 0; k < grp->nnodes; k++) {
      PetscInt n = grp->nodes[k];
      PetscCheck(B->dep[n] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s group \"%s\": node %" PetscInt_FMT " depends on spider \"%s\"; name the spider's group to %s its node", what, name, B->ids[n], model->spiders[B->dep[n]].group, is_fix ? "fix" : "use");
      if (is_fix) B->fixmask[n] |= model->supports[i].mask;
      else {
        B->iface[n] = PETSC_TRUE;
        if (B->fixmask[n] & ((1 << B->ncomp[n]) - 1)) nfixed_iface++;
      }
    }
    PetscCheck(!nfixed_iface, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-interface group \"%s\" has %" PetscInt_FMT " nodes with DOFs fixed by -fix: a DOF cannot be both fixed and a boundary DOF", name, nfixed_iface);
  }
  PetscFunctionReturn(0);
}

static PetscInt Root(PetscInt *up, PetscInt n)
{
  while (up[n] != n) n = up[n] = up[up[n]];
  return n;
}

static void Join(PetscInt *up, PetscInt a, PetscInt b)
{
  a = Root(up, a);
  b = Root(up, b);
  if (a != b) up[PetscMax(a, b)] = PetscMin(a, b);
}

/* The connected parts of the model: nodes joined by elements (solids, beams, shells) and by
   spiders (RBE2 and RBE3 tie a group's nodes to the spider's node). A part with no fixed DOF
   and no interface node is free to move as a rigid body while the rest is held: when other parts
   are held that is a model error (coincident nodes not merged, a loose element), named here
   instead of surfacing as extra "rigid" modes or a singular factorization. */
static PetscErrorCode ConnectedParts(CmsModel model, RootBuild *B)
{
  PetscInt *up, *part, nparts = 0, nfree = 0, first = -1, count_first = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc2(B->nn, &up, B->nn, &part));
  for (PetscInt n = 0; n < B->nn; n++) up[n] = n;
  for (PetscInt e = 0; e < B->ne; e++)
    for (PetscInt k = B->eptr[e] + 1; k < B->eptr[e + 1]; k++) Join(up, B->eind[B->eptr[e]], B->eind[k]);
  for (PetscInt s = 0; s < B->nsp; s++)
    for (PetscInt k = 0; k < B->sp_grp[s]->nnodes; k++) Join(up, B->sp_node[s], B->sp_grp[s]->nodes[k]);
  for (PetscInt n = 0; n < B->nn; n++) part[n] = -1;
  for (PetscInt n = 0; n < B->nn; n++) { /* number the parts that carry DOF */
    PetscInt r = Root(up, n);
    if (!B->ncomp[n]) continue;
    if (part[r] < 0) part[r] = nparts++;
  }
  if (nparts > 1) {
    PetscBool *held;
    PetscInt  *size, *node;
    PetscCall(PetscCalloc3(nparts, &held, nparts, &size, nparts, &node));
    for (PetscInt p = 0; p < nparts; p++) node[p] = -1;
    for (PetscInt n = 0; n < B->nn; n++) {
      PetscInt p;
      if (!B->ncomp[n]) continue;
      p = part[Root(up, n)];
      size[p]++;
      if (node[p] < 0) node[p] = n;
      if (B->fixmask[n] || B->iface[n]) held[p] = PETSC_TRUE;
    }
    for (PetscInt p = 0; p < nparts; p++)
      if (!held[p]) {
        if (first < 0) {
          first       = node[p];
          count_first = size[p];
        }
        nfree++;
      }
    PetscCall(PetscFree3(held, size, node));
  }
  model->nparts_global = nparts;
  PetscCall(PetscFree2(up, part));
  if (nfree && nfree < nparts) { /* some parts are held, these are not (a model held nowhere is free as a whole) */
    char msg[512];
    PetscCall(PetscSNPrintf(msg, sizeof(msg), "the model falls apart into %" PetscInt_FMT " parts not connected by elements or spiders, and %" PetscInt_FMT " of them have no support (-fix) and no interface node, e.g. the part of %" PetscInt_FMT " nodes with node %" PetscInt_FMT " at (%g, %g, %g): it would move freely (merge coincident nodes in the mesher, connect, support or remove the part)", nparts, nfree, count_first, B->ids[first], (double)B->xyz[3 * first], (double)B->xyz[3 * first + 1], (double)B->xyz[3 * first + 2]));
    PetscCheck(model->allow_free_parts, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s; -cms_allow_free_components lets it through", msg);
    PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "flexcms: warning: %s\n", msg));
  }
  PetscFunctionReturn(0);
}

/* The nodes of the groups a layer above asked to know (CmsModelSetKeepGroups). */
static PetscErrorCode KeepGroups(CmsModel model, RootBuild *B)
{
  const char *list = model->keep_groups;
  size_t      i    = 0;

  PetscFunctionBeginUser;
  while (list[i]) {
    char     name[CMS_NAME_LEN];
    size_t   n = 0;
    PetscInt g, s;

    while (list[i] == ',' || list[i] == ' ') i++;
    if (!list[i]) break;
    while (list[i] && list[i] != ',' && n + 1 < CMS_NAME_LEN) name[n++] = list[i++];
    while (n && name[n - 1] == ' ') n--;
    name[n] = 0;
    while (list[i] && list[i] != ',') i++;
    PetscCall(CmsMeshFindGroup(B->mesh, name, &g));
    PetscCheck(g >= 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s: group \"%s\" is not a physical group of mesh %s", model->keep_opt, name, model->mesh_path);
    PetscCall(SpiderOfGroup(model, name, &s));
    if (s >= 0) B->keep[B->sp_node[s]] = 1;
    else
      for (PetscInt k = 0; k < B->mesh->groups[g].nnodes; k++) B->keep[B->mesh->groups[g].nodes[k]] = 1;
  }
  PetscFunctionReturn(0);
}

/* Equations in the new node order, contiguous per rank: every component that is neither absent,
   dependent nor fixed; after a rank's last node the multipliers of the RBE3 spiders it holds. */
static PetscErrorCode Equations(CmsModel model, RootBuild *B, RootPackets *P)
{
  PetscInt nn = B->nn;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < nn; k++) {
    PetscInt n = B->order[k];
    for (PetscInt c = 0; c < CMS_MAX_COMP; c++) {
      PetscInt *eq = &B->node_eq[n * CMS_MAX_COMP + c];
      if (c >= B->ncomp[n]) *eq = CMS_EQ_NONE;
      else if (B->dep[n] >= 0) *eq = CMS_EQ_DEPENDENT;
      else if (B->fixmask[n] & (1 << c)) {
        *eq = CMS_EQ_FIXED;
        B->nfixed++;
      } else {
        *eq = B->neq++;
        P->eq_count[B->npart[n]]++;
        if (B->iface[n]) B->nbound++;
      }
    }
    if (k == nn - 1 || B->npart[B->order[k + 1]] != B->npart[n])
      for (PetscInt s = 0; s < model->nspiders; s++)
        if (model->spiders[s].type == CMS_SPIDER_RBE3 && B->npart[B->sp_node[s]] == B->npart[n]) {
          model->spiders[s].lag_eq = B->neq;
          B->neq += 6;
          B->nlag += 6;
          P->eq_count[B->npart[n]] += 6;
        }
  }
  PetscCheck(B->neq > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "every DOF of mesh %s is fixed", model->mesh_path);
  for (PetscInt s = 0; s < model->nspiders; s++)
    for (PetscInt c = 0; c < 6; c++) model->spiders[s].eq[c] = B->node_eq[B->sp_node[s] * CMS_MAX_COMP + c];
  PetscFunctionReturn(0);
}

/* Node packets in the new order: id, ncomp, interface, spider, attach, keep, eq[6]; coords. */
static PetscErrorCode NodePackets(RootBuild *B, RootPackets *P)
{
  PetscInt nn = B->nn;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc4(B->size, &P->nint, B->size, &P->nreal, B->size, &P->eint, B->size, &P->ereal));
  PetscCall(PetscMalloc2((size_t)nn * CMS_NODE_INTS, &P->node_buf_i, (size_t)nn * 3, &P->node_buf_r));
  for (PetscInt k = 0; k < nn; k++) {
    PetscInt n = B->order[k], *bi = &P->node_buf_i[(size_t)k * CMS_NODE_INTS];
    bi[0] = B->ids[n];
    bi[1] = B->ncomp[n];
    bi[2] = B->iface[n];
    bi[3] = B->dep[n];
    bi[4] = B->attach[n];
    bi[5] = B->keep[n];
    for (PetscInt c = 0; c < CMS_MAX_COMP; c++) bi[6 + c] = B->node_eq[n * CMS_MAX_COMP + c];
    for (PetscInt d = 0; d < 3; d++) P->node_buf_r[3 * k + d] = B->xyz[3 * n + d];
    P->nint[B->npart[n]] += CMS_NODE_INTS;
    P->nreal[B->npart[n]] += 3;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode RootBuildDestroy(RootBuild *B)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree2(B->eptr, B->eind));
  PetscCall(PetscFree3(B->newidx, B->order, B->node_eq));
  PetscCall(PetscFree2(B->epart, B->npart));
  PetscCall(PetscFree7(B->ids, B->xyz, B->ncomp, B->dep, B->attach, B->fixmask, B->iface));
  PetscCall(PetscFree3(B->pm_of, B->in_sp, B->keep));
  for (PetscInt s = 0; B->rbe3_w && s < B->nsp; s++) PetscCall(PetscFree(B->rbe3_w[s]));
  PetscCall(PetscFree(B->rbe3_w));
  PetscCall(PetscFree2(B->sp_node, B->sp_grp));
  PetscFunctionReturn(0);
}

PetscErrorCode RootBuildPackets(CmsModel model, const CmsMesh *mesh, PetscMPIInt size, RootPackets *P)
{
  RootBuild      B;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&B, sizeof(B)));
  B.mesh = mesh;
  B.size = size;
  B.nsp  = model->nspiders;
  ierr   = CheckParts(model, mesh);
  if (!ierr) ierr = CmsModelShellsCheck(model, mesh);
  if (!ierr) ierr = NodesCreate(model, &B);
  if (!ierr) ierr = Spiders(model, &B);
  if (!ierr) ierr = PointMasses(model, &B);
  if (!ierr) ierr = KeepGroups(model, &B);
  if (!ierr) {
    PetscCall(CmsLogStagePush(CMS_STAGE_PARTITION));
    ierr = Partition(model, &B, P);
    if (!ierr) ierr = SupportsAndInterfaces(model, &B);
    if (!ierr) ierr = ConnectedParts(model, &B);
    if (!ierr) ierr = Equations(model, &B, P);
    if (!ierr) ierr = NodePackets(&B, P);
    if (!ierr) ierr = ElementPackets(model, &B, P);
    PetscCall(CmsLogStagePop());
  }
  P->globals[0] = B.nn;
  P->globals[1] = B.neq;
  P->globals[2] = B.nfixed;
  P->globals[3] = B.nbound;
  P->globals[4] = mesh->nelems + mesh->nlines + mesh->nshells;
  P->globals[5] = mesh->nlines;
  P->globals[6] = B.npoints;
  P->globals[7] = B.nlag;
  P->globals[8] = model->nparts_global;
  PetscCall(RootBuildDestroy(&B));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}
