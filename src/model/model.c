/* The distributed model: options, set-up on the mesh rank, distribution of nodes and elements. */
#include "flexcms.h"
#include <petscblaslapack.h>

PetscErrorCode CmsModelCreate(MPI_Comm comm, CmsModel *model)
{
  CmsModel m;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&m));
  m->comm           = comm;
  m->node_order_bfs = PETSC_TRUE;
  *model  = m;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelSetFromOptions(CmsModel model)
{
  char     *specs[256], type[32];
  PetscInt  n = 256;
  PetscBool set, found = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscOptionsBegin(model->comm, NULL, "flexcms model", NULL);
  PetscCall(PetscOptionsString("-mesh", "Gmsh MSH 4.1 mesh file (ASCII or binary)", NULL, model->mesh_path, model->mesh_path, sizeof(model->mesh_path), NULL));
  PetscCall(PetscOptionsStringArray("-fix", "Fixed supports: group[:components],... (components among x,y,z; default all)", NULL, specs, &n, &set));
  if (set) {
    PetscCall(CmsModelParseSupports(model, n, specs));
    for (PetscInt i = 0; i < n; i++) PetscCall(PetscFree(specs[i]));
  }
  n = 256;
  PetscCall(PetscOptionsStringArray("-interface", "Interface groups: every DOF of their nodes is a boundary DOF", NULL, specs, &n, &set));
  if (set) {
    PetscCall(PetscFree(model->interfaces));
    PetscCall(PetscCalloc1(n, &model->interfaces));
    model->ninterfaces = n;
    for (PetscInt i = 0; i < n; i++) {
      PetscCall(PetscStrncpy(model->interfaces[i], specs[i], CMS_NAME_LEN));
      PetscCall(PetscFree(specs[i]));
    }
  }
  {
    const char *orders[] = {"input", "bfs"};
    PetscInt    o        = model->node_order_bfs ? 1 : 0;
    PetscCall(PetscOptionsEList("-cms_node_order", "Node numbering inside a rank: bfs (breadth-first, locality of the sparse products) or input (the mesh file's order)", NULL, orders, 2, orders[o], &o, NULL));
    model->node_order_bfs = (PetscBool)(o == 1);
  }
  PetscCall(PetscStrncpy(type, CmsAssemblyTypes[model->assembly], sizeof(type)));
  PetscCall(PetscOptionsString("-cms_assembly", "Assembly of K and M: csr (own CSR pattern and values, fast) or petsc (MATPREALLOCATOR and MatSetValues, a cross-check)", NULL, type, type, sizeof(type), NULL));
  { /* read where the products are made (CmsMatMatMult); here for -help and an early check of the value */
    PetscBool blocks = PETSC_TRUE;
    PetscCall(PetscOptionsBool("-cms_spmm_node_blocks", "Sparse x dense products multiply alpha I_3 node blocks (the mass of solid elements) with one scalar per 3 x 3 block", NULL, blocks, &blocks, NULL));
  }
  PetscOptionsEnd();
  for (PetscInt i = 0; i < 2 && !found; i++) {
    PetscCall(PetscStrcmp(type, CmsAssemblyTypes[i], &found));
    if (found) model->assembly = (CmsAssemblyType)i;
  }
  PetscCheck(found, model->comm, PETSC_ERR_USER_INPUT, "-cms_assembly %s: use csr or petsc", type);
  PetscCall(CmsModelAttachmentsSetFromOptions(model));
  PetscFunctionReturn(0);
}

/* Re-raise on every rank an error that happened on the mesh rank only. */
static PetscErrorCode RootStatus(MPI_Comm comm, PetscErrorCode ierr, const char what[])
{
  PetscErrorCode code = ierr;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Bcast(&code, 1, MPI_INT, 0, comm));
  PetscCheck(!code, comm, code, "%s failed (see the message above)", what);
  PetscFunctionReturn(0);
}

/* Packets sent to each rank, built on the mesh rank. */
typedef struct {
  PetscMPIInt *nint, *nreal; /* per rank: node ints/reals */
  PetscMPIInt *eint, *ereal; /* per rank: element ints/reals */
  PetscInt    *node_buf_i;   /* nodes in new order: id, ncomp, interface, spider, attach, eq[6] */
  PetscReal   *node_buf_r;   /* coords */
  PetscInt    *elem_buf_i;   /* per element: type, prop, id, nen, kc, dep[nen], eq[kc*nen] */
  PetscReal   *elem_buf_r;   /* coords[3*nen] */
  PetscInt     globals[8];   /* nnodes, neq, nfixed, nboundary, nelems, nbeams, npoints, nlag */
  PetscInt    *node_count, *eq_count;
  PetscInt     type_count[CMS_ELEM_NTYPES];
  PetscReal    point_mass;   /* total of the point masses */
} RootPackets;

#define NODE_INTS (5 + CMS_MAX_COMP)

/* Group indices of the mesh by name, with a clear error for a missing one. */
static PetscErrorCode FindGroup(CmsModel model, const CmsMesh *mesh, const char name[], const char what[], PetscInt *g)
{
  PetscFunctionBeginUser;
  PetscCall(CmsMeshFindGroup(mesh, name, g));
  PetscCheck(*g >= 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s group \"%s\" is not a physical group of mesh %s", what, name, model->mesh_path);
  PetscFunctionReturn(0);
}

/* RBE3 weights of the group's nodes (in group order): 1 each, or the tributary area: every solid
   element face whose nodes are all in the group shares its (flat, corner-node) area equally
   among its nodes. */
static PetscErrorCode Rbe3Weights(CmsModel model, const CmsMesh *mesh, PetscInt s, const CmsGroup *grp, const PetscInt in_sp[], PetscReal w[])
{
  const CmsSpider *sp = &model->spiders[s];
  PetscInt        *pos;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < grp->nnodes; k++) w[k] = sp->weights == CMS_RBE3_UNIFORM ? 1.0 : 0.0;
  if (sp->weights == CMS_RBE3_UNIFORM) PetscFunctionReturn(0);
  PetscCall(PetscMalloc1(mesh->nnodes, &pos));
  for (PetscInt k = 0; k < grp->nnodes; k++) pos[grp->nodes[k]] = k;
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
  PetscCall(PetscFree(pos));
  {
    PetscReal tot = 0;
    for (PetscInt k = 0; k < grp->nnodes; k++) tot += w[k];
    PetscCheck(tot > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "RBE3 spider \"%s\": no solid element face lies in the group, so tributary-area weights are undefined; use -spider_%s_weights uniform", sp->group, sp->group);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode RootBuildPackets(CmsModel model, const CmsMesh *mesh, PetscMPIInt size, RootPackets *P, CmsTimer *timer)
{
  PetscMPIInt *epart, *npart;
  PetscInt     nn0 = mesh->nnodes, nsp = model->nspiders, nn = nn0, ne, neq = 0, nfixed = 0, nbound = 0, npoints = 0, max_id = 0;
  PetscInt    *fixmask, *newidx, *order, *node_eq, *ncomp, *dep, *attach, *eptr, *eind, *sp_node, *pm_of, *in_sp, nlag = 0;
  PetscReal  **rbe3_w;
  const CmsGroup **sp_grp; /* each spider's group */
  PetscBool   *iface;
  PetscReal   *xyz;
  PetscInt    *ids;

  PetscFunctionBeginUser;
  /* materials of the solids and of the beam groups */
  {
    PetscInt *mat_used;
    PetscCall(PetscCalloc1(model->nmat, &mat_used));
    for (PetscInt e = 0; e < mesh->nelems; e++) mat_used[mesh->elem_group[e] >= 0 ? mesh->elem_group[e] : model->nmat - 1]++;
    for (PetscInt e = 0; e < mesh->nlines; e++) mat_used[mesh->line_group[e]]++;
    PetscCall(CmsMaterialsCheckUsed(model, mat_used));
    PetscCall(PetscFree(mat_used));
  }
  for (PetscInt b = 0; b < model->nbeamgroups; b++) {
    PetscInt g, nl = 0;
    PetscCall(FindGroup(model, mesh, model->beamgroups[b].group, "-beams", &g));
    for (PetscInt e = 0; e < mesh->nlines; e++)
      if (mesh->line_group[e] == g) nl++;
    PetscCheck(nl > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-beams group \"%s\" has no 2-node line elements", model->beamgroups[b].group);
  }

  /* nodes: the mesh's, then one new node per spider without -spider_<group>_node */
  for (PetscInt n = 0; n < nn0; n++) max_id = PetscMax(max_id, mesh->node_ids[n]);
  PetscCall(PetscMalloc1(PetscMax(nsp, 1), &sp_node));
  PetscCall(PetscMalloc1(PetscMax(nsp, 1), &sp_grp));
  for (PetscInt s = 0; s < nsp; s++) {
    if (model->spiders[s].mesh_node >= 0) {
      sp_node[s] = -1;
      for (PetscInt n = 0; n < nn0; n++)
        if (mesh->node_ids[n] == model->spiders[s].mesh_node) sp_node[s] = n;
      PetscCheck(sp_node[s] >= 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spider \"%s\": -spider_%s_node %" PetscInt_FMT " is not a node of the model", model->spiders[s].group, model->spiders[s].group, model->spiders[s].mesh_node);
    } else sp_node[s] = nn++;
  }
  PetscCall(PetscMalloc7(nn, &ids, 3 * nn, &xyz, nn, &ncomp, nn, &dep, nn, &attach, nn, &fixmask, nn, &iface));
  PetscCall(PetscMalloc2(nn, &pm_of, nn, &in_sp));
  PetscCall(PetscCalloc1(PetscMax(nsp, 1), &rbe3_w));
  for (PetscInt n = 0; n < nn; n++) {
    ncomp[n]  = 3;
    dep[n]    = -1;
    in_sp[n]  = -1;
    attach[n] = -1;
    pm_of[n]  = -1;
    if (n < nn0) {
      ids[n] = mesh->node_ids[n];
      for (PetscInt d = 0; d < 3; d++) xyz[3 * n + d] = mesh->coords[3 * n + d];
    }
  }
  for (PetscInt e = 0; e < 2 * mesh->nlines; e++) ncomp[mesh->line_nodes[e]] = 6;
  /* spiders: dependents, position, independent node */
  for (PetscInt s = 0; s < nsp; s++) {
    CmsSpider      *sp = &model->spiders[s];
    PetscInt        g;
    const CmsGroup *grp;
    PetscReal       c[3] = {0, 0, 0};

    PetscCall(FindGroup(model, mesh, sp->group, "-spider", &g));
    grp = sp_grp[s] = &mesh->groups[g];
    PetscCheck(grp->nnodes > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spider group \"%s\" has no node of the model", sp->group);
    for (PetscInt k = 0; k < grp->nnodes; k++) {
      PetscInt n = grp->nodes[k];
      PetscCheck(in_sp[n] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spiders \"%s\" and \"%s\" overlap: node %" PetscInt_FMT " is in both groups", model->spiders[in_sp[n]].group, sp->group, mesh->node_ids[n]);
      PetscCheck(n != sp_node[s], PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spider \"%s\": its independent node %" PetscInt_FMT " is in its own group", sp->group, mesh->node_ids[n]);
      in_sp[n] = s;
      if (sp->type == CMS_SPIDER_RBE2) dep[n] = s;
      for (PetscInt d = 0; d < 3; d++) c[d] += mesh->coords[3 * n + d] / grp->nnodes;
    }
    sp->ndep   = grp->nnodes;
    sp->lag_eq = -1;
    if (sp->type == CMS_SPIDER_RBE3) {
      PetscReal *xg, radius, cw[3] = {0, 0, 0};
      PetscCall(PetscMalloc1(grp->nnodes, &rbe3_w[s]));
      PetscCall(PetscMalloc1(3 * grp->nnodes, &xg));
      PetscCall(Rbe3Weights(model, mesh, s, grp, in_sp, rbe3_w[s]));
      for (PetscInt k = 0; k < grp->nnodes; k++)
        for (PetscInt d = 0; d < 3; d++) xg[3 * k + d] = mesh->coords[3 * grp->nodes[k] + d];
      for (PetscInt k = 0; k < grp->nnodes; k++)
        for (PetscInt d = 0; d < 3; d++) cw[d] += rbe3_w[s][k] * xg[3 * k + d];
      /* default reference point: the weighted centroid (translation = the weighted average) */
      if (sp_node[s] >= nn0 && !sp->has_point) {
        PetscReal ws = 0;
        for (PetscInt k = 0; k < grp->nnodes; k++) ws += rbe3_w[s][k];
        for (PetscInt d = 0; d < 3; d++) c[d] = ws > 0 ? cw[d] / ws : c[d];
      }
      {
        const PetscReal *xs = sp_node[s] >= nn0 ? (sp->has_point ? sp->x : c) : &mesh->coords[3 * sp_node[s]];
        PetscErrorCode   ierr = CmsElemRbe3Fit(grp->nnodes, xg, rbe3_w[s], xs, sp->group, sp->Ainv, &sp->wsum, &radius);
        PetscCall(PetscFree(xg));
        PetscCall(ierr);
      }
      /* constraint rows of the order of the stiffness entries: E_max times the patch radius */
      sp->lag_scale = 0;
      for (PetscInt m = 0; m < model->nmat; m++) sp->lag_scale = PetscMax(sp->lag_scale, model->mat[m].E);
      sp->lag_scale *= radius;
    }
    if (sp_node[s] >= nn0) {
      if (!sp->has_point)
        for (PetscInt d = 0; d < 3; d++) sp->x[d] = c[d];
      ids[sp_node[s]] = max_id + 1 + s;
      for (PetscInt d = 0; d < 3; d++) xyz[3 * sp_node[s] + d] = sp->x[d];
    } else
      for (PetscInt d = 0; d < 3; d++) sp->x[d] = mesh->coords[3 * sp_node[s] + d];
    /* RBE2: the dependents must determine all three rotations of the spider node: some
       dependent has rotations itself (a beam node), or the translational ones are not all on
       one line through the spider point (RBE3: checked by its fit above) */
    PetscBool rot_dep = (PetscBool)(sp->type == CMS_SPIDER_RBE3);
    for (PetscInt k = 0; k < grp->nnodes; k++) rot_dep = (PetscBool)(rot_dep || ncomp[grp->nodes[k]] == 6);
    if (!rot_dep) {
      PetscReal J[9] = {0}, w[3], work[16];
      PetscBLASInt three = 3, lwork = 16, info;
      for (PetscInt k = 0; k < grp->nnodes; k++) {
        const PetscReal *xn = &mesh->coords[3 * grp->nodes[k]];
        PetscReal        r[3] = {xn[0] - sp->x[0], xn[1] - sp->x[1], xn[2] - sp->x[2]}, rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        for (PetscInt i = 0; i < 3; i++)
          for (PetscInt j = 0; j < 3; j++) J[3 * i + j] += (i == j ? rr : 0) - r[i] * r[j];
      }
      LAPACKsyev_("N", "U", &three, J, &three, w, work, &lwork, &info);
      PetscCheck(!info && w[0] > 1e-10 * w[2] && w[2] > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spider \"%s\": its %" PetscInt_FMT " node(s) are collinear with the spider point, so a rotation of the spider is not determined; use a group that spans a surface, or move the point (-spider_%s_point)", sp->group, grp->nnodes, sp->group);
    }
    sp->node_id             = ids[sp_node[s]];
    ncomp[sp_node[s]]       = 6;
    attach[sp_node[s]]      = s;
  }
  for (PetscInt s = 0; s < nsp; s++) PetscCheck(dep[sp_node[s]] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "spider \"%s\": its independent node depends on spider \"%s\" (chained spiders are not supported)", model->spiders[s].group, model->spiders[dep[sp_node[s]]].group);
  /* point masses */
  for (PetscInt q = 0; q < model->npmgroups; q++) {
    PetscInt  g, s = -1;
    PetscBool inertia = PETSC_FALSE;
    PetscCall(FindGroup(model, mesh, model->pmgroups[q].group, "-pointmass", &g));
    for (PetscInt k = 0; k < 9; k++) inertia = (PetscBool)(inertia || model->pmgroups[q].inertia[k] != 0);
    for (PetscInt t = 0; t < nsp; t++) {
      PetscBool same;
      PetscCall(PetscStrcmp(model->spiders[t].group, model->pmgroups[q].group, &same));
      if (same) s = t;
    }
    if (s >= 0) { /* a point mass on a spider group sits on the spider's node */
      PetscCheck(pm_of[sp_node[s]] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "node %" PetscInt_FMT " has two point masses", ids[sp_node[s]]);
      pm_of[sp_node[s]] = q;
      npoints++;
      continue;
    }
    PetscCheck(mesh->groups[g].nnodes > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "point-mass group \"%s\" has no node of the model", model->pmgroups[q].group);
    for (PetscInt k = 0; k < mesh->groups[g].nnodes; k++) {
      PetscInt n = mesh->groups[g].nodes[k];
      PetscCheck(pm_of[n] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "node %" PetscInt_FMT " has two point masses", ids[n]);
      PetscCheck(!inertia || ncomp[n] == 6, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "point-mass group \"%s\": node %" PetscInt_FMT " has no rotational DOF for the inertia (put the mass on a beam or spider node)", model->pmgroups[q].group, ids[n]);
      PetscCheck(dep[n] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "point-mass group \"%s\": node %" PetscInt_FMT " depends on a spider; put the mass on the spider (-pointmass <spider group>)", model->pmgroups[q].group, ids[n]);
      pm_of[n] = q;
      npoints++;
    }
  }

  /* elements: solids, beams, point masses; METIS on the solids and beams */
  ne = mesh->nelems + mesh->nlines;
  PetscCall(CmsStagePush(timer, CMS_STAGE_PARTITION));
  PetscCall(PetscMalloc2(ne + 1, &eptr, mesh->elem_ptr[mesh->nelems] + 2 * mesh->nlines, &eind));
  eptr[0] = 0;
  for (PetscInt e = 0; e < mesh->nelems; e++) eptr[e + 1] = mesh->elem_ptr[e + 1];
  PetscCall(PetscArraycpy(eind, mesh->elem_nodes, mesh->elem_ptr[mesh->nelems]));
  for (PetscInt e = 0; e < mesh->nlines; e++) {
    PetscInt k          = mesh->nelems + e;
    eptr[k + 1]         = eptr[k] + 2;
    eind[eptr[k]]       = mesh->line_nodes[2 * e];
    eind[eptr[k] + 1]   = mesh->line_nodes[2 * e + 1];
  }
  PetscCall(PetscMalloc2(ne + npoints, &epart, nn, &npart));
  PetscCall(CmsMeshPartition(ne, eptr, eind, nn0, size, epart, npart));
  for (PetscInt s = 0; s < nsp; s++)
    if (sp_node[s] >= nn0) npart[sp_node[s]] = npart[sp_grp[s]->nodes[0]];
  /* new node numbering: by owning rank; inside a rank breadth-first (locality, default) or input order */
  PetscCall(PetscMalloc3(nn, &newidx, nn, &order, (size_t)nn * CMS_MAX_COMP, &node_eq));
  PetscCall(PetscCalloc2(size, &P->node_count, size, &P->eq_count));
  if (model->node_order_bfs) PetscCall(CmsMeshLocalityOrder(ne, eptr, eind, nn0, nn, npart, size, newidx));
  else {
    PetscInt *pos;
    PetscCall(PetscCalloc1(size + 1, &pos));
    for (PetscInt n = 0; n < nn; n++) pos[npart[n] + 1]++;
    for (PetscMPIInt r = 0; r < size; r++) pos[r + 1] += pos[r];
    for (PetscInt n = 0; n < nn; n++) newidx[n] = pos[npart[n]]++;
    PetscCall(PetscFree(pos));
  }
  for (PetscInt n = 0; n < nn; n++) {
    order[newidx[n]] = n;
    P->node_count[npart[n]]++;
  }

  /* supports and interfaces: a group carrying a spider means the spider's node */
  for (PetscInt n = 0; n < nn; n++) {
    fixmask[n] = 0;
    iface[n]   = PETSC_FALSE;
  }
  for (PetscInt i = 0; i < model->nsupports + model->ninterfaces; i++) {
    PetscBool   is_fix = (PetscBool)(i < model->nsupports);
    const char *name   = is_fix ? model->supports[i].group : model->interfaces[i - model->nsupports];
    PetscInt    g, s = -1, nfixed_iface = 0;

    PetscCall(FindGroup(model, mesh, name, is_fix ? "-fix" : "-interface", &g));
    for (PetscInt t = 0; t < nsp; t++) {
      PetscBool same;
      PetscCall(PetscStrcmp(model->spiders[t].group, name, &same));
      if (same) s = t;
    }
    if (s >= 0) {
      PetscInt n = sp_node[s];
      if (is_fix) fixmask[n] |= model->supports[i].mask;
      else {
        PetscCheck(!fixmask[n], PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-interface group \"%s\": the spider's node has DOFs fixed by -fix: a DOF cannot be both fixed and a boundary DOF", name);
        iface[n] = PETSC_TRUE;
      }
      continue;
    }
    PetscCheck(mesh->groups[g].nnodes > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s group \"%s\" has no node of the model", is_fix ? "-fix" : "-interface", name);
    if (is_fix) { /* every requested component must exist on some node of the group */
      PetscInt have = 0;
      for (PetscInt k = 0; k < mesh->groups[g].nnodes; k++) have |= (1 << ncomp[mesh->groups[g].nodes[k]]) - 1;
      PetscCheck(model->supports[i].mask == (1 << CMS_MAX_COMP) - 1 || !(model->supports[i].mask & ~have), PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-fix %s: the group's nodes have no rotational DOF (solid nodes have ux, uy, uz only; tie them to a spider to fix rotations)", name);
    }
    for (PetscInt k = 0; k < mesh->groups[g].nnodes; k++) {
      PetscInt n = mesh->groups[g].nodes[k];
      PetscCheck(dep[n] < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s group \"%s\": node %" PetscInt_FMT " depends on spider \"%s\"; name the spider's group to %s its node", is_fix ? "-fix" : "-interface", name, ids[n], model->spiders[dep[n]].group, is_fix ? "fix" : "use");
      if (is_fix) fixmask[n] |= model->supports[i].mask;
      else {
        iface[n] = PETSC_TRUE;
        if (fixmask[n] & ((1 << ncomp[n]) - 1)) nfixed_iface++;
      }
    }
    PetscCheck(!nfixed_iface, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-interface group \"%s\" has %" PetscInt_FMT " nodes with DOFs fixed by -fix: a DOF cannot be both fixed and a boundary DOF", name, nfixed_iface);
  }
  /* equations in the new node order: contiguous per rank */
  for (PetscInt k = 0; k < nn; k++) {
    PetscInt n = order[k];
    for (PetscInt c = 0; c < CMS_MAX_COMP; c++) {
      PetscInt *eq = &node_eq[n * CMS_MAX_COMP + c];
      if (c >= ncomp[n]) *eq = CMS_EQ_NONE;
      else if (dep[n] >= 0) *eq = CMS_EQ_DEPENDENT;
      else if (fixmask[n] & (1 << c)) {
        *eq = CMS_EQ_FIXED;
        nfixed++;
      } else {
        *eq = neq++;
        P->eq_count[npart[n]]++;
        if (iface[n]) nbound++;
      }
    }
    if (k == nn - 1 || npart[order[k + 1]] != npart[n]) /* the rank's last node: then its RBE3 multipliers */
      for (PetscInt s = 0; s < nsp; s++)
        if (model->spiders[s].type == CMS_SPIDER_RBE3 && npart[sp_node[s]] == npart[n]) {
          model->spiders[s].lag_eq = neq;
          neq += 6;
          nlag += 6;
          P->eq_count[npart[n]] += 6;
        }
  }
  PetscCheck(neq > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "every DOF of mesh %s is fixed", model->mesh_path);
  for (PetscInt s = 0; s < nsp; s++)
    for (PetscInt c = 0; c < 6; c++) model->spiders[s].eq[c] = node_eq[sp_node[s] * CMS_MAX_COMP + c];

  /* node packets */
  PetscCall(PetscCalloc4(size, &P->nint, size, &P->nreal, size, &P->eint, size, &P->ereal));
  PetscCall(PetscMalloc2((size_t)nn * NODE_INTS, &P->node_buf_i, (size_t)nn * 3, &P->node_buf_r));
  for (PetscInt k = 0; k < nn; k++) {
    PetscInt n = order[k], *bi = &P->node_buf_i[(size_t)k * NODE_INTS];
    bi[0] = ids[n];
    bi[1] = ncomp[n];
    bi[2] = iface[n];
    bi[3] = dep[n];
    bi[4] = attach[n];
    for (PetscInt c = 0; c < CMS_MAX_COMP; c++) bi[5 + c] = node_eq[n * CMS_MAX_COMP + c];
    for (PetscInt d = 0; d < 3; d++) P->node_buf_r[3 * k + d] = xyz[3 * n + d];
    P->nint[npart[n]] += NODE_INTS;
    P->nreal[npart[n]] += 3;
  }
  /* element packets, grouped by rank: solids, beams, then point masses (on the node's rank) */
  {
    PetscInt  ntot = ne + npoints, ni = 0, nr = 0, *ioff, *roff, *etype, *eprop, *eid, *enodes_ptr, *enodes, q = 0;
    PetscCall(PetscMalloc5(ntot, &etype, ntot, &eprop, ntot, &eid, ntot + 1, &enodes_ptr, eptr[ne] + npoints, &enodes));
    PetscCall(PetscArraycpy(enodes, eind, eptr[ne]));
    PetscCall(PetscArraycpy(enodes_ptr, eptr, ne + 1));
    for (PetscInt e = 0; e < mesh->nelems; e++) {
      etype[e] = mesh->elem_type[e];
      eprop[e] = mesh->elem_group[e] >= 0 ? mesh->elem_group[e] : model->nmat - 1;
      eid[e]   = mesh->elem_ids[e];
    }
    for (PetscInt e = 0; e < mesh->nlines; e++) {
      PetscInt k = mesh->nelems + e;
      etype[k]   = CMS_ELEM_BEAM2;
      eid[k]     = mesh->line_ids[e];
      eprop[k]   = -1;
      for (PetscInt b = 0; b < model->nbeamgroups; b++) {
        PetscBool same;
        PetscCall(PetscStrcmp(model->beamgroups[b].group, mesh->groups[mesh->line_group[e]].name, &same));
        if (same) eprop[k] = b;
      }
    }
    for (PetscInt n = 0; n < nn; n++)
      if (pm_of[n] >= 0) {
        PetscInt k           = ne + q++;
        etype[k]             = CMS_ELEM_POINT;
        eprop[k]             = pm_of[n];
        eid[k]               = ids[n];
        enodes[eptr[ne] + q - 1] = n;
        enodes_ptr[k + 1]    = enodes_ptr[k] + 1;
        epart[k]             = npart[n];
        P->point_mass += model->pmgroups[pm_of[n]].m;
      }
    PetscCall(PetscArrayzero(P->type_count, CMS_ELEM_NTYPES));
    for (PetscInt e = 0; e < ntot; e++) {
      PetscInt nen = enodes_ptr[e + 1] - enodes_ptr[e], kc = CmsElemKernelComp((CmsElemType)etype[e], ncomp[enodes[enodes_ptr[e]]]);
      P->eint[epart[e]] += 5 + nen + kc * nen;
      P->ereal[epart[e]] += 3 * nen;
      P->type_count[etype[e]]++;
    }
    /* RBE3 constraint elements: (node, multipliers 0-2, 3-5) on the node's rank, (reference
       node, multipliers) on the reference's rank; not counted as mesh elements */
    for (PetscInt s = 0; s < nsp; s++) {
      const CmsGroup *grp = sp_grp[s];
      if (model->spiders[s].type != CMS_SPIDER_RBE3) continue;
      for (PetscInt k = 0; k < grp->nnodes; k++) {
        P->eint[npart[grp->nodes[k]]] += 5 + 3 + 3 * 3;
        P->ereal[npart[grp->nodes[k]]] += 9;
      }
      P->eint[npart[sp_node[s]]] += 5 + 2 + 2 * 6;
      P->ereal[npart[sp_node[s]]] += 6;
    }
    PetscCall(PetscMalloc2(size, &ioff, size, &roff));
    for (PetscMPIInt r = 0; r < size; r++) {
      ioff[r] = ni;
      roff[r] = nr;
      ni += P->eint[r];
      nr += P->ereal[r];
    }
    PetscCall(PetscMalloc2(ni, &P->elem_buf_i, nr, &P->elem_buf_r));
    for (PetscInt e = 0; e < ntot; e++) {
      PetscInt        r = epart[e], nen = enodes_ptr[e + 1] - enodes_ptr[e];
      PetscInt        kc = CmsElemKernelComp((CmsElemType)etype[e], ncomp[enodes[enodes_ptr[e]]]);
      PetscInt       *bi = &P->elem_buf_i[ioff[r]];
      PetscReal      *br = &P->elem_buf_r[roff[r]];
      const PetscInt *en = &enodes[enodes_ptr[e]];

      bi[0] = etype[e];
      bi[1] = eprop[e];
      bi[2] = eid[e];
      bi[3] = nen;
      bi[4] = kc;
      for (PetscInt a = 0; a < nen; a++) {
        bi[5 + a] = dep[en[a]];
        for (PetscInt c = 0; c < kc; c++) bi[5 + nen + a * kc + c] = node_eq[en[a] * CMS_MAX_COMP + c];
        for (PetscInt d = 0; d < 3; d++) br[3 * a + d] = xyz[3 * en[a] + d];
      }
      ioff[r] += 5 + nen + kc * nen;
      roff[r] += 3 * nen;
    }
    for (PetscInt s = 0; s < nsp; s++) {
      const CmsSpider *sp  = &model->spiders[s];
      const CmsGroup  *grp = sp_grp[s];
      if (sp->type != CMS_SPIDER_RBE3) continue;
      for (PetscInt k = 0; k <= grp->nnodes; k++) {
        PetscBool  ref = (PetscBool)(k == grp->nnodes);
        PetscInt   n = ref ? sp_node[s] : grp->nodes[k], r = npart[n], nen = ref ? 2 : 3, kc = ref ? 6 : 3;
        PetscInt  *bi = &P->elem_buf_i[ioff[r]];
        PetscReal *br = &P->elem_buf_r[roff[r]];

        bi[0] = CMS_ELEM_RBE3;
        bi[1] = s;
        bi[2] = ids[n];
        bi[3] = nen;
        bi[4] = kc;
        for (PetscInt a = 0; a < nen; a++) bi[5 + a] = -1;
        for (PetscInt c = 0; c < kc; c++) bi[5 + nen + c] = node_eq[n * CMS_MAX_COMP + c];
        for (PetscInt c = 0; c < 6; c++) bi[5 + nen + kc + c] = sp->lag_eq + c;
        for (PetscInt d = 0; d < 3 * nen; d++) br[d] = 0;
        for (PetscInt d = 0; d < 3; d++) br[d] = xyz[3 * n + d];
        if (!ref) br[3] = rbe3_w[s][k]; /* the multiplier slots carry the node's weight */
        else
          for (PetscInt d = 0; d < 3; d++) br[3 + d] = sp->x[d];
        ioff[r] += 5 + nen + kc * nen;
        roff[r] += 3 * nen;
      }
    }
    PetscCall(PetscFree2(ioff, roff));
    PetscCall(PetscFree5(etype, eprop, eid, enodes_ptr, enodes));
  }
  P->globals[0] = nn;
  P->globals[1] = neq;
  P->globals[2] = nfixed;
  P->globals[3] = nbound;
  P->globals[4] = mesh->nelems;
  P->globals[5] = mesh->nlines;
  P->globals[6] = npoints;
  P->globals[7] = nlag;
  PetscCall(PetscFree2(eptr, eind));
  PetscCall(PetscFree3(newidx, order, node_eq));
  PetscCall(PetscFree2(epart, npart));
  PetscCall(PetscFree7(ids, xyz, ncomp, dep, attach, fixmask, iface));
  PetscCall(PetscFree2(pm_of, in_sp));
  for (PetscInt s = 0; s < nsp; s++) PetscCall(PetscFree(rbe3_w[s]));
  PetscCall(PetscFree(rbe3_w));
  PetscCall(PetscFree(sp_node));
  PetscCall(PetscFree(sp_grp));
  PetscCall(CmsStagePop(timer));
  PetscFunctionReturn(0);
}

static PetscErrorCode RootPacketsDestroy(RootPackets *P)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree4(P->nint, P->nreal, P->eint, P->ereal));
  PetscCall(PetscFree2(P->node_buf_i, P->node_buf_r));
  PetscCall(PetscFree2(P->elem_buf_i, P->elem_buf_r));
  PetscCall(PetscFree2(P->node_count, P->eq_count));
  PetscFunctionReturn(0);
}

static PetscErrorCode ScatterBuffer(MPI_Comm comm, const PetscMPIInt counts[], const void *sendbuf, MPI_Datatype type, size_t tsize, PetscMPIInt *nrecv, void **recvbuf)
{
  PetscMPIInt rank, size, *displs = NULL;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Scatter(counts, 1, MPI_INT, nrecv, 1, MPI_INT, 0, comm));
  if (rank == 0) {
    PetscCall(PetscMalloc1(size, &displs));
    displs[0] = 0;
    for (PetscMPIInt r = 1; r < size; r++) displs[r] = displs[r - 1] + counts[r - 1];
  }
  PetscCall(PetscMalloc(PetscMax(*nrecv, 1) * tsize, recvbuf));
  PetscCallMPI(MPI_Scatterv(sendbuf, counts, displs, type, *recvbuf, *nrecv, type, 0, comm));
  PetscCall(PetscFree(displs));
  PetscFunctionReturn(0);
}

/* Group names and dimensions broadcast from the mesh rank. */
static PetscErrorCode BroadcastGroups(CmsModel model, const CmsMesh *mesh)
{
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(model->comm, &rank));
  if (rank == 0) model->ngroups = mesh->ngroups;
  PetscCallMPI(MPI_Bcast(&model->ngroups, 1, MPIU_INT, 0, model->comm));
  PetscCall(PetscMalloc2(model->ngroups, &model->group_name, model->ngroups, &model->group_dim));
  if (rank == 0)
    for (PetscInt g = 0; g < model->ngroups; g++) {
      PetscCall(PetscStrncpy(model->group_name[g], mesh->groups[g].name, CMS_NAME_LEN));
      model->group_dim[g] = mesh->groups[g].dim;
    }
  if (model->ngroups) {
    PetscCallMPI(MPI_Bcast(model->group_name, (PetscMPIInt)(model->ngroups * CMS_NAME_LEN), MPI_CHAR, 0, model->comm));
    PetscCallMPI(MPI_Bcast(model->group_dim, (PetscMPIInt)model->ngroups, MPIU_INT, 0, model->comm));
  }
  PetscFunctionReturn(0);
}

/* Unpack this rank's elements; build the assembled ("generalized") equation lists: kernel
   DOFs of independent nodes, then 6 per spider touched. */
static PetscErrorCode UnpackElements(CmsModel model, const PetscInt *bi, PetscMPIInt n)
{
  PetscInt ne = 0, nnod = 0, nk = 0, ng = 0;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < n; k += 5 + bi[k + 3] * (1 + bi[k + 4])) {
    PetscInt nen = bi[k + 3], kc = bi[k + 4], nsp = 0, sp[CMS_ELEM_MAX_NODES];
    ne++;
    nnod += nen;
    nk += kc * nen;
    for (PetscInt a = 0; a < nen; a++) {
      PetscInt d = bi[k + 5 + a], j;
      if (d < 0) {
        ng += kc;
        continue;
      }
      for (j = 0; j < nsp; j++)
        if (sp[j] == d) break;
      if (j == nsp) sp[nsp++] = d;
    }
    ng += 6 * nsp;
  }
  model->nelems = ne;
  PetscCall(PetscMalloc4(ne, &model->elem_type, ne, &model->elem_id, ne, &model->elem_mat, ne + 1, &model->elem_ptr));
  PetscCall(PetscMalloc3(ne + 1, &model->elem_kptr, ne + 1, &model->elem_gptr, PetscMax(nnod, 1), &model->elem_dep));
  PetscCall(PetscMalloc2(PetscMax(nk, 1), &model->elem_keq, PetscMax(ng, 1), &model->elem_geq));
  model->elem_ptr[0] = model->elem_kptr[0] = model->elem_gptr[0] = 0;
  ne                                                                = 0;
  for (PetscInt k = 0; k < n; k += 5 + bi[k + 3] * (1 + bi[k + 4]), ne++) {
    PetscInt        nen = bi[k + 3], kc = bi[k + 4], nsp = 0, sp[CMS_ELEM_MAX_NODES];
    const PetscInt *dep = &bi[k + 5], *eq = &bi[k + 5 + nen];
    PetscInt       *g   = &model->elem_geq[model->elem_gptr[ne]];

    model->elem_type[ne]    = (CmsElemType)bi[k];
    model->elem_mat[ne]     = bi[k + 1];
    model->elem_id[ne]      = bi[k + 2];
    model->elem_ptr[ne + 1] = model->elem_ptr[ne] + nen;
    model->elem_kptr[ne + 1] = model->elem_kptr[ne] + kc * nen;
    PetscCall(PetscArraycpy(&model->elem_dep[model->elem_ptr[ne]], dep, nen));
    PetscCall(PetscArraycpy(&model->elem_keq[model->elem_kptr[ne]], eq, kc * nen));
    for (PetscInt a = 0; a < nen; a++)
      if (dep[a] < 0)
        for (PetscInt c = 0; c < kc; c++) *g++ = eq[a * kc + c];
    for (PetscInt a = 0; a < nen; a++) {
      PetscInt j;
      if (dep[a] < 0) continue;
      for (j = 0; j < nsp; j++)
        if (sp[j] == dep[a]) break;
      if (j < nsp) continue;
      sp[nsp++] = dep[a];
      for (PetscInt c = 0; c < 6; c++) *g++ = model->spiders[dep[a]].eq[c];
    }
    model->elem_gptr[ne + 1] = (PetscInt)(g - model->elem_geq);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelSetUp(CmsModel model, CmsTimer *timer)
{
  PetscMPIInt    rank, size, n;
  CmsMesh        mesh;
  RootPackets    P;
  PetscErrorCode ierr = 0;
  void          *buf_i, *buf_r;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(model->comm, &rank));
  PetscCallMPI(MPI_Comm_size(model->comm, &size));
  PetscCall(PetscMemzero(&mesh, sizeof(mesh)));
  PetscCall(PetscMemzero(&P, sizeof(P)));
  PetscCheck(model->mesh_path[0], model->comm, PETSC_ERR_USER_INPUT, "no mesh: give -mesh file.msh");

  PetscCall(CmsStagePush(timer, CMS_STAGE_READ));
  if (rank == 0) {
    const char **bn;
    ierr = PetscMalloc1(PetscMax(model->nbeamgroups, 1), &bn);
    for (PetscInt b = 0; !ierr && b < model->nbeamgroups; b++) bn[b] = model->beamgroups[b].group;
    if (!ierr) ierr = CmsMeshLoadGmshBeams(model->mesh_path, model->nbeamgroups, bn, &mesh);
    (void)PetscFree(bn);
  }
  PetscCall(RootStatus(model->comm, ierr, "reading the mesh"));
  PetscCall(CmsStagePop(timer));

  PetscCall(BroadcastGroups(model, &mesh));
  ierr = CmsDofMapCheckGroups(model);
  if (!ierr) ierr = CmsMaterialsSetFromOptions(model);
  if (ierr && rank == 0) PetscCall(CmsMeshDestroy(&mesh));
  PetscCall(ierr);
  for (PetscInt b = 0; b < model->nbeamgroups; b++) {
    model->beamgroups[b].mat = model->nmat - 1;
    for (PetscInt g = 0; g < model->ngroups; g++) {
      PetscBool same;
      PetscCall(PetscStrcmp(model->group_name[g], model->beamgroups[b].group, &same));
      if (same) model->beamgroups[b].mat = g;
    }
  }

  if (rank == 0) {
    ierr = RootBuildPackets(model, &mesh, size, &P, timer);
    PetscCall(CmsMeshDestroy(&mesh));
    if (ierr) PetscCall(RootPacketsDestroy(&P));
  }
  PetscCall(RootStatus(model->comm, ierr, "setting up the model"));

  PetscCall(CmsStagePush(timer, CMS_STAGE_PARTITION));
  PetscCallMPI(MPI_Bcast(P.globals, 8, MPIU_INT, 0, model->comm));
  PetscCallMPI(MPI_Bcast(P.type_count, CMS_ELEM_NTYPES, MPIU_INT, 0, model->comm));
  PetscCallMPI(MPI_Bcast(&P.point_mass, 1, MPIU_REAL, 0, model->comm));
  if (model->nspiders) PetscCallMPI(MPI_Bcast(model->spiders, (PetscMPIInt)(model->nspiders * sizeof(CmsSpider)), MPI_BYTE, 0, model->comm));
  model->nnodes_global    = P.globals[0];
  model->neq_global       = P.globals[1];
  model->nfixed_global    = P.globals[2];
  model->nboundary_global = P.globals[3];
  model->nelems_global    = P.globals[4];
  model->nbeams_global    = P.globals[5];
  model->npoints_global   = P.globals[6];
  model->nlag_global      = P.globals[7];
  model->mass_points      = P.point_mass;
  PetscCall(PetscArraycpy(model->elem_type_count, P.type_count, CMS_ELEM_NTYPES));
  PetscCallMPI(MPI_Scatter(P.node_count, 1, MPIU_INT, &model->nnodes, 1, MPIU_INT, 0, model->comm));
  PetscCallMPI(MPI_Scatter(P.eq_count, 1, MPIU_INT, &model->neq, 1, MPIU_INT, 0, model->comm));
  PetscCallMPI(MPI_Exscan(&model->nnodes, &model->node_start, 1, MPIU_INT, MPI_SUM, model->comm));
  PetscCallMPI(MPI_Exscan(&model->neq, &model->eq_start, 1, MPIU_INT, MPI_SUM, model->comm));
  if (rank == 0) model->node_start = model->eq_start = 0;

  /* owned nodes */
  PetscCall(ScatterBuffer(model->comm, P.nint, P.node_buf_i, MPIU_INT, sizeof(PetscInt), &n, &buf_i));
  PetscCall(ScatterBuffer(model->comm, P.nreal, P.node_buf_r, MPIU_REAL, sizeof(PetscReal), &n, &buf_r));
  PetscCall(PetscMalloc4(model->nnodes, &model->node_ids, 3 * model->nnodes, &model->coords, CMS_MAX_COMP * model->nnodes, &model->node_eq, PetscMax(model->neq, 1), &model->eq_boundary));
  PetscCall(PetscMalloc3(model->nnodes, &model->node_ncomp, model->nnodes, &model->node_spider, model->nnodes, &model->node_attach));
  {
    const PetscInt *bi = (const PetscInt *)buf_i;
    PetscInt        k  = 0;
    model->ndof        = 0;
    for (PetscInt a = 0; a < model->nnodes; a++) {
      const PetscInt *ni = &bi[a * NODE_INTS];
      model->node_ids[a]    = ni[0];
      model->node_ncomp[a]  = ni[1];
      model->node_spider[a] = ni[3];
      model->node_attach[a] = ni[4];
      model->ndof += ni[1];
      for (PetscInt c = 0; c < CMS_MAX_COMP; c++) {
        PetscInt eq                          = ni[5 + c];
        model->node_eq[a * CMS_MAX_COMP + c] = eq;
        if (eq >= 0) {
          PetscCheck(eq == model->eq_start + k, PETSC_COMM_SELF, PETSC_ERR_PLIB, "equation numbering is not contiguous");
          model->eq_boundary[k++] = ni[2] ? PETSC_TRUE : PETSC_FALSE;
        }
      }
    }
    for (; k < model->neq; k++) model->eq_boundary[k] = PETSC_FALSE; /* RBE3 multipliers */
    PetscCall(PetscArraycpy(model->coords, (PetscReal *)buf_r, 3 * model->nnodes));
  }
  PetscCall(PetscFree(buf_i));
  PetscCall(PetscFree(buf_r));
  PetscCallMPI(MPI_Exscan(&model->ndof, &model->dof_start, 1, MPIU_INT, MPI_SUM, model->comm));
  if (rank == 0) model->dof_start = 0;
  PetscCallMPI(MPI_Allreduce(&model->ndof, &model->ndof_global, 1, MPIU_INT, MPI_SUM, model->comm));

  /* elements */
  PetscCall(ScatterBuffer(model->comm, P.eint, P.elem_buf_i, MPIU_INT, sizeof(PetscInt), &n, &buf_i));
  PetscCall(UnpackElements(model, (const PetscInt *)buf_i, n));
  PetscCall(PetscFree(buf_i));
  PetscCall(ScatterBuffer(model->comm, P.ereal, P.elem_buf_r, MPIU_REAL, sizeof(PetscReal), &n, &buf_r));
  model->elem_coords = (PetscReal *)buf_r;
  if (rank == 0) PetscCall(RootPacketsDestroy(&P));
  PetscCall(CmsStagePop(timer));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelGetBoundaryIS(CmsModel model, IS *is_b)
{
  PetscInt *idx, nb = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(model->neq, &idx));
  for (PetscInt k = 0; k < model->neq; k++)
    if (model->eq_boundary[k]) idx[nb++] = model->eq_start + k;
  PetscCall(ISCreateGeneral(model->comm, nb, idx, PETSC_OWN_POINTER, is_b));
  PetscFunctionReturn(0);
}

/* A fixed pseudo-random weight in [-1, 1) for (node id, component): splitmix64. */
static PetscReal HashWeight(PetscInt id, PetscInt c)
{
  uint64_t z = (uint64_t)id * 6364136223846793005ULL + (uint64_t)c * 1442695040888963407ULL + 0x9E3779B97F4A7C15ULL;
  z          = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z          = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z          = z ^ (z >> 31);
  return (PetscReal)(z >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

PetscErrorCode CmsModelGetSignWeights(CmsModel model, Vec *w)
{
  PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCall(VecCreateMPI(model->comm, model->neq, model->neq_global, w));
  PetscCall(VecZeroEntries(*w));
  PetscCall(VecGetArray(*w, &a));
  for (PetscInt n = 0; n < model->nnodes; n++)
    for (PetscInt c = 0; c < model->node_ncomp[n]; c++) {
      PetscInt eq = model->node_eq[n * CMS_MAX_COMP + c];
      if (eq >= 0) a[eq - model->eq_start] = HashWeight(model->node_ids[n], c);
    }
  PetscCall(VecRestoreArray(*w, &a));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelDestroy(CmsModel *model)
{
  CmsModel m = *model;

  PetscFunctionBeginUser;
  if (!m) PetscFunctionReturn(0);
  PetscCall(PetscFree(m->supports));
  PetscCall(PetscFree(m->interfaces));
  PetscCall(PetscFree2(m->mat, m->mat_name));
  PetscCall(PetscFree2(m->group_name, m->group_dim));
  PetscCall(PetscFree(m->spiders));
  PetscCall(PetscFree(m->beamgroups));
  PetscCall(PetscFree(m->pmgroups));
  PetscCall(PetscFree4(m->node_ids, m->coords, m->node_eq, m->eq_boundary));
  PetscCall(PetscFree3(m->node_ncomp, m->node_spider, m->node_attach));
  PetscCall(PetscFree4(m->elem_type, m->elem_id, m->elem_mat, m->elem_ptr));
  PetscCall(PetscFree3(m->elem_kptr, m->elem_gptr, m->elem_dep));
  PetscCall(PetscFree2(m->elem_keq, m->elem_geq));
  PetscCall(PetscFree(m->elem_coords));
  PetscCall(MatDestroy(&m->K));
  PetscCall(MatDestroy(&m->M));
  PetscCall(PetscFree(m));
  *model = NULL;
  PetscFunctionReturn(0);
}
