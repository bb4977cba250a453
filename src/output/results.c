/* The results file (HDF5, schema in the README), written in parallel and atomically. */
#include <slepcversion.h>
#include "flexcms.h"
#include "cms_h5.h"
#include "output_impl.h"

/* Mode-major block [nf][local dofs] of the final shapes in the /dofs order: fixed DOFs as zeros,
   the DOFs eliminated by an RBE2 spider recovered from its node (u = u_s + theta_s x r). */
static PetscErrorCode ShapesLocal(CmsModel model, Mat Phi, PetscInt nf, PetscReal **out)
{
  const PetscScalar *p;
  PetscInt           nd = model->ndof, ld, ns = model->nspiders;
  PetscReal         *s, *S;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(nf * nd, 1), &s));
  PetscCall(PetscCalloc1(PetscMax(6 * ns * nf, 1), &S));
  PetscCall(MatDenseGetLDA(Phi, &ld));
  PetscCall(MatDenseGetArrayRead(Phi, &p));
  for (PetscInt q = 0; q < ns; q++)
    for (PetscInt c = 0; c < 6; c++) {
      PetscInt eq = model->spiders[q].eq[c];
      if (eq >= model->eq_start && eq < model->eq_start + model->neq)
        for (PetscInt j = 0; j < nf; j++) S[(q * 6 + c) * nf + j] = PetscRealPart(p[(eq - model->eq_start) + j * ld]);
    }
  if (ns) PetscCall(MPIU_Allreduce(MPI_IN_PLACE, S, (PetscMPIInt)(6 * ns * nf), MPIU_REAL, MPIU_SUM, model->comm));
  for (PetscInt a = 0, k = 0; a < model->nnodes; a++)
    for (PetscInt c = 0; c < model->node_ncomp[a]; c++, k++) {
      PetscInt eq = model->node_eq[a * CMS_MAX_COMP + c];
      for (PetscInt j = 0; j < nf; j++) {
        PetscReal v = 0;
        if (eq >= 0) v = PetscRealPart(p[(eq - model->eq_start) + j * ld]);
        else if (eq == CMS_EQ_DEPENDENT) {
          PetscInt         q   = model->node_spider[a];
          const PetscReal *xs  = model->spiders[q].x, *xa = &model->coords[3 * a];
          const PetscReal  r[3] = {xa[0] - xs[0], xa[1] - xs[1], xa[2] - xs[2]};
          const PetscReal *Sq  = &S[q * 6 * nf];
          if (c < 3) {
            PetscInt i1 = (c + 1) % 3, i2 = (c + 2) % 3;
            v = Sq[c * nf + j] + Sq[(3 + i1) * nf + j] * r[i2] - Sq[(3 + i2) * nf + j] * r[i1];
          } else v = Sq[c * nf + j];
        }
        s[j * nd + k] = v;
      }
    }
  PetscCall(MatDenseRestoreArrayRead(Phi, &p));
  PetscCall(PetscFree(S));
  *out = s;
  PetscFunctionReturn(0);
}

/* /mesh and /dofs for the written nodes (sel: all nodes, or the -output_nodes subset). */
static PetscErrorCode WriteMeshAndDofs(CmsH5 h5, CmsModel model, const CmsNodeSelection *sel)
{
  PetscInt   nn = sel->nkeep, nd = sel->nkdof;
  PetscInt   g2[2] = {sel->nkeep_global, 3}, s2[2] = {sel->keep_start, 0}, c2[2] = {nn, 3};
  PetscInt   gd = sel->nkdof_global, sd = sel->kdof_start;
  PetscInt  *dn, *dc, *deq, *db, *att, *nc, *ids, *spi, *off;
  PetscReal *xyz;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc6(PetscMax(nn, 1), &att, PetscMax(nn, 1), &nc, PetscMax(nn, 1), &ids, PetscMax(nn, 1), &spi, 3 * PetscMax(nn, 1), &xyz, model->nnodes + 1, &off));
  off[0] = 0;
  for (PetscInt a = 0; a < model->nnodes; a++) off[a + 1] = off[a] + model->node_ncomp[a];
  for (PetscInt i = 0; i < nn; i++) {
    PetscInt a = sel->keep[i];
    att[i]     = model->node_attach[a] >= 0 ? 1 : 0;
    nc[i]      = model->node_ncomp[a];
    ids[i]     = model->node_ids[a];
    spi[i]     = model->node_spider[a];
    for (PetscInt d = 0; d < 3; d++) xyz[3 * i + d] = model->coords[3 * a + d];
  }
  PetscCall(CmsH5WriteReal(h5, "/mesh/coordinates", 2, g2, s2, c2, xyz));
  PetscCall(CmsH5WriteInt(h5, "/mesh/node_ids", 1, &g2[0], &s2[0], &c2[0], ids));
  PetscCall(CmsH5WriteInt(h5, "/mesh/attachment", 1, &g2[0], &s2[0], &c2[0], att));
  PetscCall(CmsH5WriteInt(h5, "/mesh/spider", 1, &g2[0], &s2[0], &c2[0], spi));
  PetscCall(CmsH5WriteInt(h5, "/mesh/ncomp", 1, &g2[0], &s2[0], &c2[0], nc));
  PetscCall(PetscMalloc4(PetscMax(nd, 1), &dn, PetscMax(nd, 1), &dc, PetscMax(nd, 1), &deq, PetscMax(nd, 1), &db));
  for (PetscInt i = 0, k = 0; i < nn; i++) {
    PetscInt a = sel->keep[i];
    for (PetscInt c = 0; c < model->node_ncomp[a]; c++, k++) {
      PetscInt eq = model->node_eq[a * CMS_MAX_COMP + c];
      dn[k]       = model->node_ids[a];
      dc[k]       = c;
      deq[k]      = eq;
      db[k]       = eq >= 0 ? (PetscInt)model->eq_boundary[eq - model->eq_start] : 0;
    }
  }
  PetscCall(PetscFree6(att, nc, ids, spi, xyz, off));
  PetscCall(CmsH5WriteInt(h5, "/dofs/node", 1, &gd, &sd, &nd, dn));
  PetscCall(CmsH5WriteInt(h5, "/dofs/component", 1, &gd, &sd, &nd, dc));
  PetscCall(CmsH5WriteInt(h5, "/dofs/equation", 1, &gd, &sd, &nd, deq));
  PetscCall(CmsH5WriteInt(h5, "/dofs/boundary", 1, &gd, &sd, &nd, db));
  PetscCall(CmsH5SetAttrString(h5, "/dofs", "components", "0 ux, 1 uy, 2 uz, 3 rx, 4 ry, 5 rz (rotations on 6-DOF nodes only)"));
  PetscCall(CmsH5SetAttrString(h5, "/dofs", "equation", ">= 0 free equation, -1 fixed, -3 eliminated by an RBE2 spider (recovered in the shapes)"));
  PetscCall(PetscFree4(dn, dc, deq, db));
  /* which nodes were written */
  {
    const CmsOutputOptions *opts;
    PetscCall(CmsOutputGetOptions(&opts));
    PetscCall(CmsH5SetAttrString(h5, "/mesh", "output_nodes", sel->subset ? opts->groups : "all"));
  }
  PetscCall(CmsH5SetAttrInt(h5, "/mesh", "nodes_model", 1, &model->nnodes_global));
  PetscCall(CmsH5SetAttrInt(h5, "/mesh", "dofs_model", 1, &model->ndof_global));
  if (sel->topology)
    for (PetscInt t = 0; t < CMS_TOPO_NTYPES; t++) {
      char     name[64];
      PetscInt nen = CmsTopoNodes[t], gt[2] = {sel->ntopo[t], nen}, st[2] = {sel->tstart[t], 0}, ct[2] = {sel->tcount[t], nen};
      if (!sel->ntopo[t]) continue;
      PetscCall(PetscSNPrintf(name, sizeof(name), "/mesh/topology/%s", CmsTopoNames[t]));
      PetscCall(CmsH5WriteInt(h5, name, 2, gt, st, ct, sel->topo[t]));
      PetscCall(CmsH5SetAttrString(h5, name, "xdmf_type", CmsTopoXdmf[t]));
    }
  if (sel->topology) PetscCall(CmsH5SetAttrString(h5, "/mesh/topology", "order", "0-based rows of /mesh/coordinates, XDMF/VTK node order; elements with every node written"));
  if (model->nspiders) {
    PetscInt     ns = model->nspiders, *sid;
    const char **names;
    PetscReal   *sx;
    PetscCall(PetscMalloc3(ns, &sid, ns, &names, 3 * ns, &sx));
    for (PetscInt q = 0; q < ns; q++) {
      sid[q]   = model->spiders[q].node_id;
      names[q] = model->spiders[q].group;
      for (PetscInt d = 0; d < 3; d++) sx[3 * q + d] = model->spiders[q].x[d];
    }
    PetscCall(CmsH5WriteIntReplicated(h5, "/spiders/node_id", 1, &ns, sid));
    PetscCall(CmsH5WriteStrings(h5, "/spiders/group", ns, names));
    {
      PetscInt d2[2] = {ns, 3};
      PetscCall(CmsH5WriteRealReplicated(h5, "/spiders/position", 2, d2, sx));
    }
    {
      const char **types;
      PetscInt     nrbe3 = 0;
      PetscCall(PetscMalloc1(ns, &types));
      for (PetscInt q = 0; q < ns; q++) {
        types[q] = model->spiders[q].type == CMS_SPIDER_RBE3 ? (model->spiders[q].weights == CMS_RBE3_AREA ? "rbe3_area" : "rbe3") : "rbe2";
        nrbe3 += model->spiders[q].type == CMS_SPIDER_RBE3;
      }
      PetscCall(CmsH5WriteStrings(h5, "/spiders/type", ns, types));
      PetscCall(CmsH5SetAttrString(h5, "/spiders", "type", nrbe3 == 0 ? "rbe2" : (nrbe3 == ns ? "rbe3" : "mixed")));
      PetscCall(PetscFree(types));
    }
    PetscCall(PetscFree3(sid, names, sx));
  }
  PetscFunctionReturn(0);
}

/* /reduced/boundary_dof[k]: the /dofs index of the boundary DOF of constraint-mode column k. */
static PetscErrorCode WriteBoundaryDofs(CmsH5 h5, CmsModel model, CmsReduction red, const CmsNodeSelection *sel)
{
  PetscInt *bd, nb = 0, bstart = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(model->neq, 1), &bd));
  for (PetscInt a = 0, k = 0; a < model->nnodes; a++)
    for (PetscInt c = 0; c < model->node_ncomp[a]; c++, k++) {
      PetscInt eq = model->node_eq[a * CMS_MAX_COMP + c];
      if (eq >= 0 && model->eq_boundary[eq - model->eq_start]) bd[nb++] = sel->dof_keep[k]; /* boundary nodes are always written */
    }
  PetscCall(CmsExclusiveScan(model->comm, nb, &bstart));
  if (red->nb == model->nboundary_global && red->nb > 0) PetscCall(CmsH5WriteInt(h5, "/reduced/boundary_dof", 1, &red->nb, &bstart, &nb, bd));
  PetscCall(PetscFree(bd));
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteAttributes(CmsH5 h5, CmsModel model, CmsReduction red, const CmsTimer *timer, PetscLogDouble t_total)
{
  char        buf[1024], *all;
  PetscMPIInt size;
  PetscInt    iv;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(model->comm, &size));
  PetscCall(CmsH5SetAttrString(h5, "/", "program", "flexcms " FLEXCMS_VERSION));
  PetscCall(CmsH5SetAttrString(h5, "/", "method", red->method));
  PetscCall(CmsH5SetAttrString(h5, "/", "mesh", model->mesh_path));
  PetscCall(PetscGetVersion(buf, sizeof(buf)));
  PetscCall(CmsH5SetAttrString(h5, "/", "petsc_version", buf));
  PetscCall(PetscSNPrintf(buf, sizeof(buf), "SLEPc %d.%d.%d", SLEPC_VERSION_MAJOR, SLEPC_VERSION_MINOR, SLEPC_VERSION_SUBMINOR));
  PetscCall(CmsH5SetAttrString(h5, "/", "slepc_version", buf));
  PetscCall(CmsBlasName(buf, sizeof(buf)));
  PetscCall(CmsH5SetAttrString(h5, "/", "blas", buf));
  PetscCall(PetscOptionsGetAll(NULL, &all));
  PetscCall(CmsH5SetAttrString(h5, "/", "options", all));
  PetscCall(PetscFree(all));
  iv = size;
  PetscCall(CmsH5SetAttrInt(h5, "/", "ranks", 1, &iv));
  PetscCall(CmsH5SetAttrInt(h5, "/", "boundary_dofs", 1, &red->nb));
  {
    PetscInt nfree = model->neq_global - model->nlag_global;
    PetscCall(CmsH5SetAttrInt(h5, "/", "free_dofs", 1, &nfree));
    PetscCall(CmsH5SetAttrInt(h5, "/", "rbe3_multipliers", 1, &model->nlag_global));
  }
  PetscCall(CmsH5SetAttrInt(h5, "/", "fixed_dofs", 1, &model->nfixed_global));
  PetscCall(CmsH5SetAttrInt(h5, "/", "nmodes_requested", 1, &red->nmodes));
  PetscCall(CmsH5SetAttrReal(h5, "/", "fmax", 1, &red->fmax));
  PetscCall(CmsH5SetAttrInt(h5, "/", "sturm_count", 1, &red->sturm_count));
  iv = red->orthonormalize;
  PetscCall(CmsH5SetAttrInt(h5, "/", "orthonormalized", 1, &iv));
  PetscCall(CmsH5SetAttrReal(h5, "/", "mass", 1, &model->mass_total));
  PetscCall(CmsH5SetAttrString(h5, "/", "units", "those of the mesh and material options (consistent system); frequency in Hz, eigenvalue in (rad/s)^2"));
  /* stages that did not run have no time attribute and are listed in "skipped"; the stage in
     progress (write) has no time yet: it is in the summary only */
  buf[0] = 0;
  for (PetscInt s = 0; s < CMS_NSTAGES; s++) {
    PetscReal v = timer->wall[s];
    PetscBool running = PETSC_FALSE;
    for (PetscInt d = 0; d < timer->depth; d++) running = (PetscBool)(running || timer->stack[d] == (CmsStage)s);
    if (running) continue;
    if (timer->ran[s]) PetscCall(CmsH5SetAttrReal(h5, "/timing", CmsStageNames[s], 1, &v));
    else {
      if (buf[0]) PetscCall(PetscStrlcat(buf, ",", sizeof(buf)));
      PetscCall(PetscStrlcat(buf, CmsStageNames[s], sizeof(buf)));
    }
  }
  PetscCall(CmsH5SetAttrString(h5, "/timing", "skipped", buf));
  {
    PetscReal v = t_total;
    PetscCall(CmsH5SetAttrReal(h5, "/timing", "total", 1, &v));
    v = red->factor.total;
    PetscCall(CmsH5SetAttrReal(h5, "/timing", "numeric_factorization", 1, &v));
    if (red->factor.phases) { /* its two phases (direct MUMPS interface only) */
      v = red->factor.analysis;
      PetscCall(CmsH5SetAttrReal(h5, "/timing", "factor_analysis", 1, &v));
      v = red->factor.numeric;
      PetscCall(CmsH5SetAttrReal(h5, "/timing", "factor_numeric", 1, &v));
    }
    if (red->factor.stats) { /* MUMPS' statistics (either interface) */
      v = red->factor.flops;
      PetscCall(CmsH5SetAttrReal(h5, "/timing", "factor_flops", 1, &v));
      v = red->factor.flops_busiest;
      PetscCall(CmsH5SetAttrReal(h5, "/timing", "factor_flops_busiest_rank", 1, &v));
      v = (PetscReal)red->factor.entries;
      PetscCall(CmsH5SetAttrReal(h5, "/timing", "factor_entries", 1, &v));
    }
  }
  PetscCall(CmsH5SetAttrInt(h5, "/timing", "numeric_factorizations", 1, &red->factor.n));
  PetscFunctionReturn(0);
}

/* Everything into the open file; *kshapes: the written shapes [nf][this rank's written DOFs]. */
static PetscErrorCode WriteAll(CmsH5 h5, CmsModel model, CmsReduction red, const CmsTimer *timer, PetscLogDouble t_total, const CmsNodeSelection *sel, CmsInvariantValues *inv, PetscReal **kshapes)
{
  PetscInt     nf = red->nf, nr = red->nr;
  PetscReal   *shapes, *freq, *rowq;
  PetscInt    *en;
  const char **kinds;

  PetscFunctionBeginUser;
  PetscCall(WriteAttributes(h5, model, red, timer, t_total));
  PetscCall(WriteMeshAndDofs(h5, model, sel));
  /* modes */
  PetscCall(PetscMalloc3(nf, &freq, nf, &en, PetscMax(nr, nf), &kinds));
  for (PetscInt j = 0; j < nf; j++) {
    freq[j]  = PetscSqrtReal(PetscMax(red->lambda[j], 0.0)) / (2 * PETSC_PI);
    en[j]    = red->enabled[j];
    kinds[j] = CmsModeKindNames[red->kind[j]];
  }
  PetscCall(CmsH5WriteRealReplicated(h5, "/modes/frequency", 1, &nf, freq));
  PetscCall(CmsH5WriteRealReplicated(h5, "/modes/eigenvalue", 1, &nf, red->lambda));
  PetscCall(CmsH5WriteRealReplicated(h5, "/modes/generalized_mass", 1, &nf, red->gen_mass));
  PetscCall(CmsH5WriteRealReplicated(h5, "/modes/generalized_stiffness", 1, &nf, red->gen_stiff));
  PetscCall(CmsH5WriteRealReplicated(h5, "/modes/residual", 1, &nf, red->residual));
  PetscCall(CmsH5WriteIntReplicated(h5, "/modes/enabled", 1, &nf, en));
  PetscCall(CmsH5WriteStrings(h5, "/modes/kind", nf, kinds));
  PetscCall(CmsH5SetAttrReal(h5, "/modes", "orthogonality_mass", 1, &red->orth_mass));
  PetscCall(CmsH5SetAttrReal(h5, "/modes", "orthogonality_stiffness", 1, &red->orth_stiff));
  PetscCall(CmsH5SetAttrString(h5, "/modes", "orthogonality_level", red->orth_full ? "full model" : (red->orth_mass >= 0 ? "reduced matrices" : "none")));
  PetscCall(CmsH5SetAttrInt(h5, "/modes", "rigid_modes", 1, &red->nrigid));
  PetscCall(CmsH5SetAttrInt(h5, "/modes", "dependent_removed", 1, &red->ndependent));
  if (red->output_shapes) {
    PetscInt   nkd = sel->nkdof, g[2] = {nf, sel->nkdof_global}, s[2] = {0, sel->kdof_start}, c[2] = {nf, nkd};
    PetscReal *ks;
    PetscCall(ShapesLocal(model, red->Phi, nf, &shapes));
    if (sel->subset) { /* only the written DOFs */
      PetscCall(PetscMalloc1(PetscMax(nf * nkd, 1), &ks));
      for (PetscInt k = 0; k < model->ndof; k++)
        if (sel->dof_keep[k] >= 0)
          for (PetscInt j = 0; j < nf; j++) ks[j * nkd + sel->dof_keep[k] - sel->kdof_start] = shapes[j * model->ndof + k];
      PetscCall(PetscFree(shapes));
    } else ks = shapes;
    PetscCall(CmsH5WriteReal(h5, "/modes/shapes", 2, g, s, c, ks));
    if (sel->topology) { /* node translations of each mode, [written nodes][3], for the XDMF attributes */
      PetscInt   nk = sel->nkeep, g2[2] = {sel->nkeep_global, 3}, s2[2] = {sel->keep_start, 0}, c2[2] = {nk, 3};
      PetscReal *tr;
      char       name[64];
      PetscCall(PetscMalloc1(PetscMax(3 * nk, 1), &tr));
      for (PetscInt j = 0; j < nf; j++) {
        for (PetscInt i = 0, k = 0; i < nk; k += model->node_ncomp[sel->keep[i]], i++)
          for (PetscInt d = 0; d < 3; d++) tr[3 * i + d] = ks[j * nkd + k + d];
        PetscCall(PetscSNPrintf(name, sizeof(name), "/modes/translations/mode_%03" PetscInt_FMT, j + 1));
        PetscCall(CmsH5WriteReal(h5, name, 2, g2, s2, c2, tr));
      }
      PetscCall(CmsH5SetAttrString(h5, "/modes/translations", "layout", "mode_NNN (from 1): [node of /mesh][ux uy uz] (written with -output_xdmf)"));
      PetscCall(PetscFree(tr));
    }
    *kshapes = ks;
  }
  /* reduced (raw CMS) model and the transformation to the final coordinates */
  {
    PetscInt d2[2] = {nr, nr}, dq[2] = {nr, nf};
    PetscCall(CmsH5WriteRealReplicated(h5, "/reduced/stiffness", 2, d2, red->Khat));
    PetscCall(CmsH5WriteRealReplicated(h5, "/reduced/mass", 2, d2, red->Mhat));
    PetscCall(PetscMalloc1(PetscMax(nr * nf, 1), &rowq));
    for (PetscInt i = 0; i < nr; i++)
      for (PetscInt j = 0; j < nf; j++) rowq[i * nf + j] = red->Q[i + j * nr];
    PetscCall(CmsH5WriteRealReplicated(h5, "/reduced/transformation", 2, dq, rowq));
    PetscCall(PetscFree(rowq));
    for (PetscInt j = 0; j < nr; j++) kinds[j] = CmsRawKindNames[red->raw_kind[j]];
    PetscCall(CmsH5WriteStrings(h5, "/reduced/kind", nr, kinds));
    PetscCall(CmsH5WriteRealReplicated(h5, "/reduced/eigenvalue", 1, &nr, red->raw_lambda));
    PetscCall(CmsH5WriteRealReplicated(h5, "/reduced/eigen_residual", 1, &nr, red->raw_resid));
    PetscCall(WriteBoundaryDofs(h5, model, red, sel));
  }
  PetscCall(PetscFree3(freq, en, kinds));
  PetscCall(CmsInvariantsCompute(h5, model, red, inv));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsOutputWrite(const char path[], CmsModel model, CmsReduction red, const CmsTimer *timer, PetscLogDouble t_total)
{
  CmsH5                   h5 = NULL;
  CmsNodeSelection        sel;
  CmsInvariantValues      inv;
  const CmsOutputOptions *opts;
  PetscReal              *kshapes = NULL;
  PetscErrorCode          ierr;
  PetscBool               created;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&inv, sizeof(inv)));
  PetscCall(CmsOutputGetOptions(&opts));
  PetscCall(CmsNodeSelectionCreate(model, opts, &sel));
  ierr    = CmsH5Create(model->comm, path, &h5);
  created = (PetscBool)!ierr;
  if (!ierr) {
    ierr = WriteAll(h5, model, red, timer, t_total, &sel, &inv, &kshapes);
    if (ierr) PetscCall(CmsH5Abort(&h5));
    else ierr = CmsH5Commit(&h5);
  }
  if (ierr) { /* release what this function made before reporting */
    PetscCall(PetscFree(kshapes));
    PetscCall(CmsInvariantValuesFree(&inv));
    PetscCall(CmsNodeSelectionDestroy(&sel));
    PetscCheck(created, model->comm, PETSC_ERR_FILE_WRITE, "cannot create the result file %s", path);
    SETERRQ(model->comm, PETSC_ERR_FILE_WRITE, "writing %s failed; the previous file (if any) is untouched", path);
  }
  /* the exports, only after the result file is in place */
  if (opts->xdmf) ierr = CmsXdmfWrite(model, red, &sel, path);
  if (!ierr && opts->mbdyn) ierr = CmsMbdynWrite(model, red, &sel, &inv, kshapes, opts->mbdyn_path);
  PetscCall(PetscFree(kshapes));
  PetscCall(CmsInvariantValuesFree(&inv));
  PetscCall(CmsNodeSelectionDestroy(&sel));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}
