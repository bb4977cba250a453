/* The results file (HDF5, schema in docs/user/output.md), written in parallel and atomically. */
#include <slepcversion.h>
#include "outputimpl.h"

#define CMS_OPTIONS_ATTR_MAX 60000 /* bytes of the options text kept as the attribute / options */

/* Mode-major block [nf][local dofs] of the final shapes in the /dofs order: fixed DOFs as zeros,
   the DOFs eliminated by an RBE2 spider recovered from its node (u = u_s + theta_s x r). */
static PetscErrorCode ShapesLocal(const CmsWriter *W, Mat Phi, PetscInt nf, PetscReal **out)
{
  const PetscScalar *p;
  PetscInt           nd = W->nodes.ndof, ld, ns = W->parts.nspider;
  PetscReal         *s, *S;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(nf * nd, 1), &s));
  PetscCall(PetscCalloc1(PetscMax(6 * ns * nf, 1), &S));
  PetscCall(MatDenseGetLDA(Phi, &ld));
  PetscCall(MatDenseGetArrayRead(Phi, &p));
  for (PetscInt q = 0; q < ns; q++)
    for (PetscInt c = 0; c < 6; c++) {
      PetscInt eq = W->parts.spider[q].eq[c];
      if (eq >= W->eqs.start && eq < W->eqs.start + W->eqs.n)
        for (PetscInt j = 0; j < nf; j++) S[(q * 6 + c) * nf + j] = PetscRealPart(p[(eq - W->eqs.start) + j * ld]);
    }
  if (ns) PetscCall(MPIU_Allreduce(MPI_IN_PLACE, S, (PetscMPIInt)(6 * ns * nf), MPIU_REAL, MPIU_SUM, W->comm));
  for (PetscInt a = 0, k = 0; a < W->nodes.n; a++)
    for (PetscInt c = 0; c < W->nodes.ncomp[a]; c++, k++) {
      PetscInt eq = W->nodes.eq[a * CMS_MAX_COMP + c];
      for (PetscInt j = 0; j < nf; j++) {
        PetscReal v = 0;
        if (eq >= 0) v = PetscRealPart(p[(eq - W->eqs.start) + j * ld]);
        else if (eq == CMS_EQ_DEPENDENT) {
          PetscInt         q   = W->nodes.spider[a];
          const PetscReal *xs  = W->parts.spider[q].x, *xa = &W->nodes.x[3 * a];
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
static PetscErrorCode WriteMeshAndDofs(CmsH5 h5, const CmsWriter *W)
{
  PetscInt   nn = W->sel.nkeep, nd = W->sel.nkdof;
  PetscInt   g2[2] = {W->sel.nkeep_global, 3}, s2[2] = {W->sel.keep_start, 0}, c2[2] = {nn, 3};
  PetscInt   gd = W->sel.nkdof_global, sd = W->sel.kdof_start;
  PetscInt  *dn, *dc, *deq, *db, *att, *nc, *ids, *spi, *off;
  PetscReal *xyz;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc6(PetscMax(nn, 1), &att, PetscMax(nn, 1), &nc, PetscMax(nn, 1), &ids, PetscMax(nn, 1), &spi, 3 * PetscMax(nn, 1), &xyz, W->nodes.n + 1, &off));
  off[0] = 0;
  for (PetscInt a = 0; a < W->nodes.n; a++) off[a + 1] = off[a] + W->nodes.ncomp[a];
  for (PetscInt i = 0; i < nn; i++) {
    PetscInt a = W->sel.keep[i];
    att[i]     = W->nodes.attach[a] >= 0 ? 1 : 0;
    nc[i]      = W->nodes.ncomp[a];
    ids[i]     = W->nodes.id[a];
    spi[i]     = W->nodes.spider[a];
    for (PetscInt d = 0; d < 3; d++) xyz[3 * i + d] = W->nodes.x[3 * a + d];
  }
  PetscCall(CmsH5WriteReal(h5, "/mesh/coordinates", 2, g2, s2, c2, xyz));
  PetscCall(CmsH5WriteInt(h5, "/mesh/node_ids", 1, &g2[0], &s2[0], &c2[0], ids));
  PetscCall(CmsH5WriteInt(h5, "/mesh/attachment", 1, &g2[0], &s2[0], &c2[0], att));
  PetscCall(CmsH5WriteInt(h5, "/mesh/spider", 1, &g2[0], &s2[0], &c2[0], spi));
  PetscCall(CmsH5WriteInt(h5, "/mesh/ncomp", 1, &g2[0], &s2[0], &c2[0], nc));
  PetscCall(PetscMalloc4(PetscMax(nd, 1), &dn, PetscMax(nd, 1), &dc, PetscMax(nd, 1), &deq, PetscMax(nd, 1), &db));
  for (PetscInt i = 0, k = 0; i < nn; i++) {
    PetscInt a = W->sel.keep[i];
    for (PetscInt c = 0; c < W->nodes.ncomp[a]; c++, k++) {
      PetscInt eq = W->nodes.eq[a * CMS_MAX_COMP + c];
      dn[k]       = W->nodes.id[a];
      dc[k]       = c;
      deq[k]      = eq;
      db[k]       = eq >= 0 ? (PetscInt)W->eqs.boundary[eq - W->eqs.start] : 0;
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
  PetscCall(CmsH5SetAttrString(h5, "/mesh", "output_nodes", W->sel.subset ? W->sel.groups : "all"));
  PetscCall(CmsH5SetAttrInt(h5, "/mesh", "nodes_model", 1, &W->nodes.nglobal));
  PetscCall(CmsH5SetAttrInt(h5, "/mesh", "dofs_model", 1, &W->nodes.ndof_global));
  if (W->sel.topology)
    for (PetscInt t = 0; t < CMS_TOPO_NTYPES; t++) {
      char     name[64];
      PetscInt nen = CmsTopoNodes[t], gt[2] = {W->sel.ntopo[t], nen}, st[2] = {W->sel.tstart[t], 0}, ct[2] = {W->sel.tcount[t], nen};
      if (!W->sel.ntopo[t]) continue;
      PetscCall(PetscSNPrintf(name, sizeof(name), "/mesh/topology/%s", CmsTopoNames[t]));
      PetscCall(CmsH5WriteInt(h5, name, 2, gt, st, ct, W->sel.topo[t]));
      PetscCall(CmsH5SetAttrString(h5, name, "xdmf_type", CmsTopoXdmf[t]));
    }
  if (W->sel.topology) PetscCall(CmsH5SetAttrString(h5, "/mesh/topology", "order", "0-based rows of /mesh/coordinates, XDMF/VTK node order; elements with every node written"));
  if (W->parts.nspider) {
    PetscInt     ns = W->parts.nspider, *sid;
    const char **names;
    PetscReal   *sx;
    PetscCall(PetscMalloc3(ns, &sid, ns, &names, 3 * ns, &sx));
    for (PetscInt q = 0; q < ns; q++) {
      sid[q]   = W->parts.spider[q].node_id;
      names[q] = W->parts.spider[q].group;
      for (PetscInt d = 0; d < 3; d++) sx[3 * q + d] = W->parts.spider[q].x[d];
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
        types[q] = W->parts.spider[q].type == CMS_SPIDER_RBE3 ? (W->parts.spider[q].weights == CMS_RBE3_AREA ? "rbe3_area" : "rbe3") : "rbe2";
        nrbe3 += W->parts.spider[q].type == CMS_SPIDER_RBE3;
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
static PetscErrorCode WriteBoundaryDofs(CmsH5 h5, const CmsWriter *W)
{
  PetscInt *bd, nb = 0, bstart = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(W->eqs.n, 1), &bd));
  for (PetscInt a = 0, k = 0; a < W->nodes.n; a++)
    for (PetscInt c = 0; c < W->nodes.ncomp[a]; c++, k++) {
      PetscInt eq = W->nodes.eq[a * CMS_MAX_COMP + c];
      if (eq >= 0 && W->eqs.boundary[eq - W->eqs.start]) bd[nb++] = W->sel.dof_keep[k]; /* boundary nodes are always written */
    }
  PetscCall(CmsExclusiveScan(W->comm, nb, &bstart));
  if (W->raw.nb == W->eqs.nboundary_global && W->raw.nb > 0) PetscCall(CmsH5WriteInt(h5, "/reduced/boundary_dof", 1, &W->raw.nb, &bstart, &nb, bd));
  PetscCall(PetscFree(bd));
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteAttributes(CmsH5 h5, const CmsWriter *W)
{
  char        buf[1024], *all;
  PetscMPIInt size;
  PetscInt    iv;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(W->comm, &size));
  PetscCall(CmsH5SetAttrString(h5, "/", "program", "flexcms " FLEXCMS_VERSION));
  PetscCall(CmsH5SetAttrString(h5, "/", "method", W->rinfo.type));
  PetscCall(CmsH5SetAttrString(h5, "/", "mesh", W->info.mesh_path));
  PetscCall(PetscGetVersion(buf, sizeof(buf)));
  PetscCall(CmsH5SetAttrString(h5, "/", "petsc_version", buf));
  PetscCall(PetscSNPrintf(buf, sizeof(buf), "SLEPc %d.%d.%d", SLEPC_VERSION_MAJOR, SLEPC_VERSION_MINOR, SLEPC_VERSION_SUBMINOR));
  PetscCall(CmsH5SetAttrString(h5, "/", "slepc_version", buf));
  PetscCall(CmsBlasName(buf, sizeof(buf)));
  PetscCall(CmsH5SetAttrString(h5, "/", "blas", buf));
  PetscCall(PetscOptionsGetAll(NULL, &all));
  /* an HDF5 attribute holds at most 64 KiB (compact storage): longer options go to a dataset */
  if (strlen(all) < CMS_OPTIONS_ATTR_MAX) PetscCall(CmsH5SetAttrString(h5, "/", "options", all));
  else {
    const char *const one[1] = {all};
    PetscCall(CmsH5SetAttrString(h5, "/", "options", "(longer than an attribute holds: the dataset /options)"));
    PetscCall(CmsH5WriteStrings(h5, "/options", 1, one));
  }
  PetscCall(PetscFree(all));
  iv = size;
  PetscCall(CmsH5SetAttrInt(h5, "/", "ranks", 1, &iv));
  PetscCall(CmsH5SetAttrInt(h5, "/", "boundary_dofs", 1, &W->raw.nb));
  {
    PetscInt nfree = W->eqs.nglobal - W->eqs.nlag_global;
    PetscCall(CmsH5SetAttrInt(h5, "/", "free_dofs", 1, &nfree));
    PetscCall(CmsH5SetAttrInt(h5, "/", "rbe3_multipliers", 1, &W->eqs.nlag_global));
  }
  PetscCall(CmsH5SetAttrInt(h5, "/", "fixed_dofs", 1, &W->eqs.nfixed_global));
  PetscCall(CmsH5SetAttrInt(h5, "/", "nmodes_requested", 1, &W->rinfo.nmodes));
  PetscCall(CmsH5SetAttrReal(h5, "/", "fmax", 1, &W->rinfo.fmax));
  PetscCall(CmsH5SetAttrInt(h5, "/", "sturm_count", 1, &W->rinfo.sturm_count));
  iv = W->modes.orthonormalized;
  PetscCall(CmsH5SetAttrInt(h5, "/", "orthonormalized", 1, &iv));
  PetscCall(CmsH5SetAttrReal(h5, "/", "mass", 1, &W->info.mass_total));
  PetscCall(CmsH5SetAttrString(h5, "/", "units", "those of the mesh and material options (consistent system); frequency in Hz, eigenvalue in (rad/s)^2"));
  /* stages that did not run have no time attribute and are listed in "skipped"; the stage in
     progress (write) has no time yet: it is in the summary only */
  buf[0] = 0;
  for (PetscInt s = 0; s < CMS_NSTAGES; s++) {
    PetscReal v = W->stages.wall[s];
    PetscBool running = W->stages.running[s];
    if (running) continue;
    if (W->stages.ran[s]) PetscCall(CmsH5SetAttrReal(h5, "/timing", CmsStageNames[s], 1, &v));
    else {
      if (buf[0]) PetscCall(PetscStrlcat(buf, ",", sizeof(buf)));
      PetscCall(PetscStrlcat(buf, CmsStageNames[s], sizeof(buf)));
    }
  }
  PetscCall(CmsH5SetAttrString(h5, "/timing", "skipped", buf));
  {
    PetscReal v = W->t_total;
    PetscCall(CmsH5SetAttrReal(h5, "/timing", "total", 1, &v));
    v = W->rinfo.factor.total;
    PetscCall(CmsH5SetAttrReal(h5, "/timing", "numeric_factorization", 1, &v));
    if (W->rinfo.factor.phases) { /* its two phases (direct MUMPS interface only) */
      v = W->rinfo.factor.analysis;
      PetscCall(CmsH5SetAttrReal(h5, "/timing", "factor_analysis", 1, &v));
      v = W->rinfo.factor.numeric;
      PetscCall(CmsH5SetAttrReal(h5, "/timing", "factor_numeric", 1, &v));
    }
    if (W->rinfo.factor.stats) { /* MUMPS' statistics (either interface) */
      v = W->rinfo.factor.flops;
      PetscCall(CmsH5SetAttrReal(h5, "/timing", "factor_flops", 1, &v));
      v = W->rinfo.factor.flops_busiest;
      PetscCall(CmsH5SetAttrReal(h5, "/timing", "factor_flops_busiest_rank", 1, &v));
      v = (PetscReal)W->rinfo.factor.entries;
      PetscCall(CmsH5SetAttrReal(h5, "/timing", "factor_entries", 1, &v));
    }
  }
  PetscCall(CmsH5SetAttrInt(h5, "/timing", "numeric_factorizations", 1, &W->rinfo.factor.n));
  PetscFunctionReturn(0);
}

/* /invariants from the body's results. */
static PetscErrorCode WriteInvariants(CmsH5 h5, const CmsWriter *W)
{
  const CmsBodyInvariants *inv = &W->inv;
  PetscInt                 nm  = inv->nm;
  PetscBool                any = PETSC_FALSE;

  PetscFunctionBeginUser;
  for (PetscInt i = 1; i <= 9; i++) any = (PetscBool)(any || inv->have[i]);
  if (!any) PetscFunctionReturn(0);
  PetscCall(CmsH5SetAttrString(h5, "/invariants", "mass", inv->lumped ? "lumped" : "consistent"));
  PetscCall(CmsH5SetAttrString(h5, "/invariants", "selection", inv->selection));
  if (inv->added[0]) PetscCall(CmsH5SetAttrString(h5, "/invariants", "added_for_exports", inv->added));
  if (inv->have[1]) PetscCall(CmsH5WriteRealReplicated(h5, "/invariants/I1", 1, (PetscInt[]){1}, &inv->I1));
  if (inv->have[2]) PetscCall(CmsH5WriteRealReplicated(h5, "/invariants/I2", 1, (PetscInt[]){3}, inv->I2));
  if (inv->have[7]) PetscCall(CmsH5WriteRealReplicated(h5, "/invariants/I7", 2, (PetscInt[]){3, 3}, inv->I7));
  if (inv->have[3]) PetscCall(CmsH5WriteRealReplicated(h5, "/invariants/I3", 2, (PetscInt[]){3, nm}, inv->I3));
  if (inv->have[4]) PetscCall(CmsH5WriteRealReplicated(h5, "/invariants/I4", 2, (PetscInt[]){3, nm}, inv->I4));
  if (inv->have[6]) PetscCall(CmsH5WriteRealReplicated(h5, "/invariants/I6", 2, (PetscInt[]){nm, nm}, inv->I6));
  if (inv->have[5]) PetscCall(CmsH5WriteRealReplicated(h5, "/invariants/I5", 3, (PetscInt[]){3, nm, nm}, inv->I5));
  if (inv->have[8]) PetscCall(CmsH5WriteRealReplicated(h5, "/invariants/I8", 3, (PetscInt[]){3, 3, nm}, inv->I8));
  if (inv->have[9]) PetscCall(CmsH5WriteRealReplicated(h5, "/invariants/I9", 3, (PetscInt[]){9, nm, nm}, inv->I9));
  PetscFunctionReturn(0);
}

/* /modes: frequencies, eigenvalues, generalized mass and stiffness, residuals, selection, kinds. */
static PetscErrorCode WriteModes(CmsH5 h5, const CmsWriter *W)
{
  const CmsReductionModes *md = &W->modes;
  PetscInt                 nf = md->nf;
  PetscReal               *freq;
  PetscInt                *en;
  const char             **kinds, **origins;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc4(PetscMax(nf, 1), &freq, PetscMax(nf, 1), &en, PetscMax(nf, 1), &kinds, PetscMax(nf, 1), &origins));
  for (PetscInt j = 0; j < nf; j++) {
    freq[j]    = md->frequency[j]; /* rigid modes: exactly 0 (their eigenvalue as computed below) */
    en[j]      = md->enabled[j];
    kinds[j]   = CmsModeKindNames[md->kind[j]];
    origins[j] = CmsRawKindNames[md->origin[j]];
  }
  PetscCall(CmsH5WriteRealReplicated(h5, "/modes/frequency", 1, &nf, freq));
  PetscCall(CmsH5WriteRealReplicated(h5, "/modes/eigenvalue", 1, &nf, md->lambda));
  PetscCall(CmsH5WriteRealReplicated(h5, "/modes/generalized_mass", 1, &nf, md->gen_mass));
  PetscCall(CmsH5WriteRealReplicated(h5, "/modes/generalized_stiffness", 1, &nf, md->gen_stiff));
  PetscCall(CmsH5WriteRealReplicated(h5, "/modes/residual", 1, &nf, md->residual));
  PetscCall(CmsH5WriteIntReplicated(h5, "/modes/enabled", 1, &nf, en));
  PetscCall(CmsH5WriteStrings(h5, "/modes/kind", nf, kinds));
  PetscCall(CmsH5WriteStrings(h5, "/modes/origin", nf, origins));
  PetscCall(CmsH5SetAttrReal(h5, "/modes", "orthogonality_mass", 1, &md->orth_mass));
  PetscCall(CmsH5SetAttrReal(h5, "/modes", "orthogonality_stiffness", 1, &md->orth_stiff));
  PetscCall(CmsH5SetAttrString(h5, "/modes", "orthogonality_level", md->orth_full ? "full model" : (md->orth_mass >= 0 ? "reduced matrices" : "none")));
  PetscCall(CmsH5SetAttrInt(h5, "/modes", "rigid_modes", 1, &md->nrigid));
  PetscCall(CmsH5SetAttrInt(h5, "/modes", "dependent_removed", 1, &md->ndependent));
  PetscCall(CmsH5SetAttrInt(h5, "/modes", "rigid_in_basis", 1, &md->nrigid_span));
  PetscCall(PetscFree4(freq, en, kinds, origins));
  PetscFunctionReturn(0);
}

/* /modes/shapes (the written DOFs) and, for the XDMF attributes, /modes/translations;
   *kshapes: the written shapes [nf][this rank's written DOFs]. */
static PetscErrorCode WriteShapes(CmsH5 h5, const CmsWriter *W, PetscReal **kshapes)
{
  const CmsBodyNodes *sel = &W->sel;
  PetscInt            nf = W->modes.nf, nkd = sel->nkdof, g[2] = {nf, sel->nkdof_global}, s[2] = {0, sel->kdof_start}, c[2] = {nf, nkd};
  PetscReal          *shapes, *ks;

  PetscFunctionBeginUser;
  PetscCall(ShapesLocal(W, W->modes.Phi, nf, &shapes));
  if (sel->subset) { /* only the written DOFs */
    PetscCall(PetscMalloc1(PetscMax(nf * nkd, 1), &ks));
    for (PetscInt k = 0; k < W->nodes.ndof; k++)
      if (sel->dof_keep[k] >= 0)
        for (PetscInt j = 0; j < nf; j++) ks[j * nkd + sel->dof_keep[k] - sel->kdof_start] = shapes[j * W->nodes.ndof + k];
    PetscCall(PetscFree(shapes));
  } else ks = shapes;
  PetscCall(CmsH5WriteReal(h5, "/modes/shapes", 2, g, s, c, ks));
  if (sel->topology) { /* node translations of each mode, [written nodes][3], for the XDMF attributes */
    PetscInt   nk = sel->nkeep, g2[2] = {sel->nkeep_global, 3}, s2[2] = {sel->keep_start, 0}, c2[2] = {nk, 3};
    PetscReal *tr;
    char       name[64];
    PetscCall(PetscMalloc1(PetscMax(3 * nk, 1), &tr));
    for (PetscInt j = 0; j < nf; j++) {
      for (PetscInt i = 0, k = 0; i < nk; k += W->nodes.ncomp[sel->keep[i]], i++)
        for (PetscInt d = 0; d < 3; d++) tr[3 * i + d] = ks[j * nkd + k + d];
      PetscCall(PetscSNPrintf(name, sizeof(name), "/modes/translations/mode_%03" PetscInt_FMT, j + 1));
      PetscCall(CmsH5WriteReal(h5, name, 2, g2, s2, c2, tr));
    }
    PetscCall(CmsH5SetAttrString(h5, "/modes/translations", "layout", "mode_NNN (from 1): [node of /mesh][ux uy uz] (written with -output_xdmf)"));
    PetscCall(PetscFree(tr));
  }
  *kshapes = ks;
  PetscFunctionReturn(0);
}

/* /reduced: the raw CMS model and the transformation to the final coordinates. */
static PetscErrorCode WriteReduced(CmsH5 h5, const CmsWriter *W)
{
  PetscInt     nr = W->raw.nr, nf = W->modes.nf, d2[2] = {nr, nr}, dq[2] = {nr, nf};
  PetscReal   *rowq;
  const char **kinds;

  PetscFunctionBeginUser;
  PetscCall(CmsH5WriteRealReplicated(h5, "/reduced/stiffness", 2, d2, W->raw.Khat));
  PetscCall(CmsH5WriteRealReplicated(h5, "/reduced/mass", 2, d2, W->raw.Mhat));
  PetscCall(PetscMalloc2(PetscMax(nr * nf, 1), &rowq, PetscMax(nr, 1), &kinds));
  for (PetscInt i = 0; i < nr; i++)
    for (PetscInt j = 0; j < nf; j++) rowq[i * nf + j] = W->modes.Q[i + j * nr];
  PetscCall(CmsH5WriteRealReplicated(h5, "/reduced/transformation", 2, dq, rowq));
  for (PetscInt j = 0; j < nr; j++) kinds[j] = CmsRawKindNames[W->raw.kind[j]];
  PetscCall(CmsH5WriteStrings(h5, "/reduced/kind", nr, kinds));
  PetscCall(CmsH5WriteRealReplicated(h5, "/reduced/eigenvalue", 1, &nr, W->raw.lambda));
  PetscCall(CmsH5WriteRealReplicated(h5, "/reduced/eigen_residual", 1, &nr, W->raw.resid));
  PetscCall(PetscFree2(rowq, kinds));
  PetscCall(WriteBoundaryDofs(h5, W));
  PetscFunctionReturn(0);
}

/* Everything into the open file; *kshapes: the written shapes [nf][this rank's written DOFs]. */
static PetscErrorCode WriteAll(CmsH5 h5, const CmsWriter *W, PetscReal **kshapes)
{
  PetscFunctionBeginUser;
  PetscCall(WriteAttributes(h5, W));
  PetscCall(WriteMeshAndDofs(h5, W));
  PetscCall(WriteModes(h5, W));
  if (W->opts->shapes) PetscCall(WriteShapes(h5, W, kshapes));
  PetscCall(CmsStressWrite(h5, W));
  PetscCall(WriteReduced(h5, W));
  PetscCall(WriteInvariants(h5, W));
  PetscCall(CmsParticipationWrite(h5, W));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsWriterGet(const CmsOutputOptions *opts, CmsModel model, CmsReduction red, CmsBody body, PetscLogDouble t_total, CmsWriter *W)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(W, sizeof(*W)));
  W->opts    = opts;
  W->t_total = t_total;
  PetscCall(CmsModelGetComm(model, &W->comm));
  PetscCall(CmsModelGetNodes(model, &W->nodes));
  PetscCall(CmsModelGetEquations(model, &W->eqs));
  PetscCall(CmsModelGetElements(model, &W->el));
  PetscCall(CmsModelGetParts(model, &W->parts));
  PetscCall(CmsModelGetInfo(model, &W->info));
  PetscCall(CmsModelGetOperators(model, &W->K, &W->M));
  PetscCall(CmsReductionGetRaw(red, &W->raw));
  PetscCall(CmsReductionGetModes(red, &W->modes));
  PetscCall(CmsReductionGetInfo(red, &W->rinfo));
  if (body) {
    PetscCall(CmsBodyGetNodes(body, &W->sel));
    PetscCall(CmsBodyGetInvariants(body, &W->inv));
    PetscCall(CmsBodyGetEffectiveMass(body, &W->em));
    PetscCall(CmsBodyGetFlexibility(body, &W->fl));
    PetscCall(CmsBodyGetStresses(body, &W->stress));
  }
  PetscCall(CmsLogStagesGet(W->comm, &W->stages));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsOutputWrite(const CmsOutputOptions *opts, CmsModel model, CmsReduction red, CmsBody body, PetscLogDouble t_total)
{
  CmsWriter      W;
  CmsH5          h5      = NULL;
  PetscReal     *kshapes = NULL;
  PetscErrorCode ierr;
  PetscBool      created;

  PetscFunctionBeginUser;
  PetscCall(CmsWriterGet(opts, model, red, body, t_total, &W));
  ierr    = CmsH5Create(W.comm, opts->path, &h5);
  created = (PetscBool)!ierr;
  if (!ierr) {
    ierr = WriteAll(h5, &W, &kshapes);
    if (ierr) PetscCall(CmsH5Abort(&h5));
    else ierr = CmsH5Commit(&h5);
  }
  if (ierr) { /* release what this function made before reporting */
    PetscCall(PetscFree(kshapes));
    PetscCheck(created, W.comm, PETSC_ERR_FILE_WRITE, "cannot create the result file %s", opts->path);
    SETERRQ(W.comm, PETSC_ERR_FILE_WRITE, "writing %s failed; the previous file (if any) is untouched", opts->path);
  }
  /* the exports, only after the result file is in place */
  if (opts->xdmf) ierr = CmsXdmfWrite(&W, opts->path);
  if (!ierr && opts->mbdyn) ierr = CmsMbdynWrite(&W, kshapes, opts->mbdyn_path);
  PetscCall(PetscFree(kshapes));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}
