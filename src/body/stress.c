/* Modal stresses and strains at the written nodes (-output_stress, -output_strain).

   For every final mode phi_k (or the enabled ones) and every solid element, the strain at each of
   the element's nodes is eps = B(xi_a) u_e with u_e the mode's displacement of the element's
   nodes (src/elements/stress.c), the stress sig = D eps with the element's material; each node
   gets the plain average over the solid elements that share it, whatever their materials (at a
   material interface the average of both sides). Shells: the bottom, mid-surface and top fibre
   stresses, global tensors, averaged over the shells at the node; beams: the section forces at
   the element ends, not averaged. The map u -> sig is linear, so the values of
   the final modes superpose with the modal coordinates of the displacement:
   sig(t) = sum_k sig_k q_k(t). docs/theory/stresses.md has the theory.

   Parallel: an element's nodes may be owned by other ranks, so the mode values of the element
   equations are gathered first (one VecScatter of the rows of Phi), the element contributions
   summed onto the owners of the nodes (a PetscSF reduction, mode_block modes at a time) and
   averaged there. Fixed DOFs are zero; the nodes eliminated by an RBE2 spider move rigidly with
   it, u = u_s + theta_s x r. */
#include "flexcms/private/bodyimpl.h"
#include <petscsf.h>
#include <string.h>

static PetscLogEvent CMS_EVENT_STRESS = 0;

/* Modes per pass of the node sums: their memory is (12 mode_block + 1) values per node the rank's
   elements touch (30 more per node with shells), whatever the number of modes */
static const PetscInt mode_block = 16;

static const char *const modes_names[]     = {"all", "enabled"};
static const char *const precision_names[] = {"double", "single"};
const char *const        CmsStressComponentNames[6] = {"xx", "yy", "zz", "xy", "yz", "zx"};

/* -output_stress_components: a comma-separated list of distinct tensor components. */
static PetscErrorCode ParseComponents(MPI_Comm comm, const char list[], CmsBodyStressOptions *o)
{
  char   buf[256], *save = NULL;
  size_t len;

  PetscFunctionBeginUser;
  PetscCall(PetscStrncpy(buf, list, sizeof(buf)));
  o->ncomp = 0;
  for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    PetscInt k;
    while (*tok == ' ') tok++;
    len = strlen(tok);
    while (len && tok[len - 1] == ' ') tok[--len] = 0;
    for (k = 0; k < 6; k++)
      if (!strcmp(tok, CmsStressComponentNames[k])) break;
    PetscCheck(k < 6, comm, PETSC_ERR_USER_INPUT, "-output_stress_components %s: unknown component \"%s\"; give a list of xx, yy, zz, xy, yz, zx", list, tok);
    for (PetscInt m = 0; m < o->ncomp; m++) PetscCheck(o->comp[m] != k, comm, PETSC_ERR_USER_INPUT, "-output_stress_components %s: component %s given twice", list, tok);
    o->comp[o->ncomp++] = k;
  }
  PetscCheck(o->ncomp > 0, comm, PETSC_ERR_USER_INPUT, "-output_stress_components needs components: a list of xx, yy, zz, xy, yz, zx");
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyStressSetFromOptions(CmsBody body)
{
  CmsBodyStressOptions *o = &body->st_opts;
  PetscInt              m = 0, p = 0;
  PetscBool             mset, pset, cset;
  char                  comps[256] = "xx,yy,zz,xy,yz,zx";

  PetscFunctionBeginUser;
  PetscOptionsBegin(body->comm, NULL, "flexcms modal stresses and strains", NULL);
  PetscCall(PetscOptionsBool("-output_stress", "Write the stress tensor of every mode at the written nodes (/modes/stress; solid elements, node average)", NULL, o->stress, &o->stress, NULL));
  PetscCall(PetscOptionsBool("-output_strain", "Write the strain tensor of every mode at the written nodes (/modes/strain; engineering shear strains)", NULL, o->strain, &o->strain, NULL));
  PetscCall(PetscOptionsEList("-output_stress_modes", "Modes with stresses and strains: all final modes or the enabled ones", NULL, modes_names, 2, modes_names[0], &m, &mset));
  PetscCall(PetscOptionsEList("-output_stress_precision", "Precision of the stress and strain datasets in the file", NULL, precision_names, 2, precision_names[0], &p, &pset));
  PetscCall(PetscOptionsString("-output_stress_components", "Tensor components written in the stress and strain datasets, in this order: a list of xx,yy,zz,xy,yz,zx", NULL, comps, comps, sizeof(comps), &cset));
  PetscOptionsEnd();
  PetscCall(ParseComponents(body->comm, comps, o));
  PetscCheck(!cset || o->stress || o->strain, body->comm, PETSC_ERR_USER_INPUT, "-output_stress_components applies to the modal stresses and strains: give -output_stress or -output_strain too");
  o->enabled_only = (PetscBool)(m == 1);
  o->single       = (PetscBool)(p == 1);
  PetscCheck(!(mset || pset) || o->stress || o->strain, body->comm, PETSC_ERR_USER_INPUT, "%s applies to the modal stresses and strains: give -output_stress or -output_strain too", mset ? "-output_stress_modes" : "-output_stress_precision");
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyStressCheckModel(CmsBody body, CmsModel model)
{
  CmsModelInfo info;

  PetscFunctionBeginUser;
  if (!body->st_opts.stress && !body->st_opts.strain) PetscFunctionReturn(0);
  PetscCall(CmsModelGetInfo(model, &info));
  PetscCheck(!info.matrices, body->comm, PETSC_ERR_USER_INPUT, "%s needs the elements of a mesh (-mesh): a model read from assembled matrices (-matrices) has none", body->st_opts.stress ? "-output_stress" : "-output_strain");
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyGetStressOptions(CmsBody body, PetscBool *stress, PetscBool *strain)
{
  PetscFunctionBeginUser;
  if (stress) *stress = body->st_opts.stress;
  if (strain) *strain = body->st_opts.strain;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyGetStresses(CmsBody body, CmsBodyStresses *st)
{
  PetscFunctionBeginUser;
  *st = body->st;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyStressReset(CmsBody body)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(body->st_modes));
  PetscCall(PetscFree(body->st_nelem));
  PetscCall(PetscFree(body->st_sigma));
  PetscCall(PetscFree(body->st_eps));
  PetscCall(PetscFree(body->st_vm));
  PetscCall(PetscFree(body->st_beam));
  PetscCall(PetscFree(body->st_shell));
  PetscCall(PetscFree(body->st_nshell));
  PetscCall(PetscFree3(body->st_beam_elem, body->st_beam_node, body->st_beam_end));
  PetscCall(PetscMemzero(&body->st, sizeof(body->st)));
  PetscFunctionReturn(0);
}

static PetscBool IsSolid(CmsElemType t)
{
  return (PetscBool)(t >= CMS_ELEM_TET4 && t <= CMS_ELEM_WEDGE6);
}

static PetscBool IsShell(CmsElemType t)
{
  return (PetscBool)(t == CMS_ELEM_TRI3 || t == CMS_ELEM_QUAD4);
}

/* The elements whose values are recovered: solids, shells, and beams for their section forces. */
static PetscBool IsRecovered(CmsElemType t)
{
  return (PetscBool)(IsSolid(t) || IsShell(t) || t == CMS_ELEM_BEAM2);
}

/* Kernel components per node of element e: 3 (solid) or 6 (beam). */
static inline PetscInt NodeComp(const CmsBodyModel *bm, PetscInt e)
{
  return (bm->el.kptr[e + 1] - bm->el.kptr[e]) / (bm->el.ptr[e + 1] - bm->el.ptr[e]);
}

/* The sorted distinct equations whose mode values the local solids and beams need: their
   free kernel DOFs and the 6 DOFs of the RBE2 spiders their dependent nodes follow. */
static PetscErrorCode NeededEquations(const CmsBodyModel *bm, PetscInt *nneed, PetscInt **need)
{
  PetscInt n = 0, *list;

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < bm->el.n; e++)
    if (IsRecovered(bm->el.type[e])) n += bm->el.kptr[e + 1] - bm->el.kptr[e] + 6 * (bm->el.ptr[e + 1] - bm->el.ptr[e]);
  PetscCall(PetscMalloc1(PetscMax(n, 1), &list));
  n = 0;
  for (PetscInt e = 0; e < bm->el.n; e++) {
    PetscInt nen = bm->el.ptr[e + 1] - bm->el.ptr[e], nc;
    if (!IsRecovered(bm->el.type[e])) continue;
    nc = NodeComp(bm, e);
    for (PetscInt a = 0; a < nen; a++) {
      PetscInt q = bm->el.dep[bm->el.ptr[e] + a];
      for (PetscInt c = 0; c < nc; c++) {
        PetscInt eq = bm->el.keq[bm->el.kptr[e] + nc * a + c];
        if (eq >= 0) list[n++] = eq;
      }
      if (q >= 0)
        for (PetscInt c = 0; c < 6; c++)
          if (bm->parts.spider[q].eq[c] >= 0) list[n++] = bm->parts.spider[q].eq[c];
    }
  }
  PetscCall(PetscSortRemoveDupsInt(&n, list));
  *nneed = n;
  *need  = list;
  PetscFunctionReturn(0);
}

/* U[i][j] = Phi(need[i], modes[j]): the rows of the distributed basis this rank needs. */
static PetscErrorCode GatherRows(Mat Phi, PetscInt nneed, const PetscInt need[], PetscInt nm, const PetscInt modes[], PetscReal **U)
{
  Vec                tmpl, loc;
  IS                 from;
  VecScatter         sc;
  const PetscScalar *l;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(nneed * nm, 1), U));
  PetscCall(MatCreateVecs(Phi, NULL, &tmpl));
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, nneed, &loc));
  PetscCall(ISCreateGeneral(PETSC_COMM_SELF, nneed, need, PETSC_USE_POINTER, &from));
  PetscCall(VecScatterCreate(tmpl, from, loc, NULL, &sc));
  for (PetscInt j = 0; j < nm; j++) {
    Vec col;
    PetscCall(MatDenseGetColumnVecRead(Phi, modes[j], &col));
    PetscCall(VecScatterBegin(sc, col, loc, INSERT_VALUES, SCATTER_FORWARD));
    PetscCall(VecScatterEnd(sc, col, loc, INSERT_VALUES, SCATTER_FORWARD));
    PetscCall(MatDenseRestoreColumnVecRead(Phi, modes[j], &col));
    PetscCall(VecGetArrayRead(loc, &l));
    for (PetscInt i = 0; i < nneed; i++) (*U)[i * nm + j] = PetscRealPart(l[i]);
    PetscCall(VecRestoreArrayRead(loc, &l));
  }
  PetscCall(VecScatterDestroy(&sc));
  PetscCall(ISDestroy(&from));
  PetscCall(VecDestroy(&loc));
  PetscCall(VecDestroy(&tmpl));
  PetscFunctionReturn(0);
}

/* The row of U of the equation eq (>= 0), or -1 (a fixed DOF: zero in every mode). */
static inline PetscInt RowOf(PetscInt eq, PetscInt nneed, const PetscInt need[])
{
  PetscInt i = -1;
  if (eq >= 0) (void)PetscFindInt(eq, nneed, need, &i);
  return i;
}

/* ue[j][nc nen], j = 0 .. nb - 1: the displacements (and, nc = 6, rotations) of the element's
   nodes in the modes j0 + j of U's nm columns. */
static void ElementDisplacements(const CmsBodyModel *bm, PetscInt e, PetscInt nm, PetscInt j0, PetscInt nb, PetscInt nneed, const PetscInt need[], const PetscReal U[], PetscReal ue[])
{
  PetscInt nen = bm->el.ptr[e + 1] - bm->el.ptr[e], nc = NodeComp(bm, e), ld = nc * nen;

  for (PetscInt a = 0; a < nen; a++) {
    PetscInt q = bm->el.dep[bm->el.ptr[e] + a];
    for (PetscInt c = 0; c < nc; c++) {
      PetscInt i = RowOf(bm->el.keq[bm->el.kptr[e] + nc * a + c], nneed, need);
      for (PetscInt j = 0; j < nb; j++) ue[j * ld + nc * a + c] = i >= 0 ? U[i * nm + j0 + j] : 0.0;
    }
    if (q >= 0) { /* u = u_s + theta_s x (x_a - x_s), theta = theta_s */
      const CmsSpider *sp = &bm->parts.spider[q];
      const PetscReal *xa = &bm->el.x[3 * (bm->el.ptr[e] + a)];
      const PetscReal  r[3] = {xa[0] - sp->x[0], xa[1] - sp->x[1], xa[2] - sp->x[2]};
      PetscInt         is[6];
      for (PetscInt c = 0; c < 6; c++) is[c] = RowOf(sp->eq[c], nneed, need);
      for (PetscInt j = 0; j < nb; j++) {
        PetscReal s[6];
        for (PetscInt c = 0; c < 6; c++) s[c] = is[c] >= 0 ? U[is[c] * nm + j0 + j] : 0.0;
        ue[j * ld + nc * a + 0] = s[0] + s[4] * r[2] - s[5] * r[1];
        ue[j * ld + nc * a + 1] = s[1] + s[5] * r[0] - s[3] * r[2];
        ue[j * ld + nc * a + 2] = s[2] + s[3] * r[1] - s[4] * r[0];
        for (PetscInt c = 3; c < nc; c++) ue[j * ld + nc * a + c] = s[c];
      }
    }
  }
}

/* The section forces of the local beams at their written ends: which ends are written and their
   node ids come from the owners of the nodes (a broadcast over the beam ends). */
static PetscErrorCode BeamForces(CmsBody body, const CmsBodyModel *bm, PetscInt nm, PetscInt nneed, const PetscInt need[], const PetscReal U[])
{
  CmsBodyStresses *st = &body->st;
  PetscInt         nb = 0, *gidx, *root, *leaf, *ids, nrows = 0;
  PetscSF          sf;
  PetscLayout      layout;
  PetscReal       *ue;

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < bm->el.n; e++) nb += bm->el.type[e] == CMS_ELEM_BEAM2;
  PetscCall(PetscMalloc4(PetscMax(2 * nb, 1), &gidx, PetscMax(2 * bm->nodes.n, 1), &root, PetscMax(2 * nb, 1), &leaf, PetscMax(2 * nb, 1), &ids));
  for (PetscInt e = 0, k = 0; e < bm->el.n; e++)
    if (bm->el.type[e] == CMS_ELEM_BEAM2)
      for (PetscInt a = 0; a < 2; a++) gidx[k++] = bm->el.node[bm->el.ptr[e] + a];
  for (PetscInt a = 0; a < bm->nodes.n; a++) root[a] = 0;
  for (PetscInt i = 0; i < body->nodes.nkeep; i++) root[body->nodes.keep[i]] = 1;
  PetscCall(PetscLayoutCreate(body->comm, &layout));
  PetscCall(PetscLayoutSetLocalSize(layout, bm->nodes.n));
  PetscCall(PetscLayoutSetUp(layout));
  PetscCall(PetscSFCreate(body->comm, &sf));
  PetscCall(PetscSFSetGraphLayout(sf, layout, 2 * nb, NULL, PETSC_COPY_VALUES, gidx));
  PetscCall(PetscLayoutDestroy(&layout));
  PetscCall(PetscSFBcastBegin(sf, MPIU_INT, root, leaf, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(sf, MPIU_INT, root, leaf, MPI_REPLACE));
  PetscCall(PetscSFBcastBegin(sf, MPIU_INT, bm->nodes.id, ids, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(sf, MPIU_INT, bm->nodes.id, ids, MPI_REPLACE));
  PetscCall(PetscSFDestroy(&sf));
  for (PetscInt k = 0; k < 2 * nb; k++) nrows += leaf[k];
  PetscCall(PetscMalloc1(PetscMax(nm * nrows * 6, 1), &body->st_beam));
  PetscCall(PetscMalloc3(PetscMax(nrows, 1), &body->st_beam_elem, PetscMax(nrows, 1), &body->st_beam_node, PetscMax(nrows, 1), &body->st_beam_end));
  PetscCall(PetscMalloc1(PetscMax(12 * nm, 1), &ue));
  for (PetscInt e = 0, k = 0, r = 0; e < bm->el.n; e++) {
    const CmsBeamGroup *grp;
    if (bm->el.type[e] != CMS_ELEM_BEAM2) continue;
    grp = &bm->parts.beam[bm->el.prop[e]];
    ElementDisplacements(bm, e, nm, 0, nm, nneed, need, U, ue);
    for (PetscInt j = 0; j < nm; j++) {
      PetscReal F[12];
      PetscCall(CmsElemBeamSectionForces(&bm->el.x[3 * bm->el.ptr[e]], &bm->parts.mat[grp->mat], &grp->sec, &ue[12 * j], F));
      for (PetscInt a = 0, rr = r; a < 2; a++)
        if (leaf[k + a]) {
          for (PetscInt c = 0; c < 6; c++) body->st_beam[(j * nrows + rr) * 6 + c] = F[6 * a + c];
          rr++;
        }
    }
    for (PetscInt a = 0; a < 2; a++, k++)
      if (leaf[k]) {
        body->st_beam_elem[r] = bm->el.id[e];
        body->st_beam_node[r] = ids[k];
        body->st_beam_end[r]  = a;
        r++;
      }
  }
  PetscCall(PetscFree(ue));
  PetscCall(PetscFree4(gidx, root, leaf, ids));
  st->nbrows = nrows;
  PetscCall(CmsExclusiveScan(body->comm, nrows, &st->brow_start));
  PetscCallMPI(MPIU_Allreduce(&nrows, &st->nbrows_global, 1, MPIU_INT, MPI_SUM, body->comm));
  st->beam      = body->st_beam;
  st->beam_elem = body->st_beam_elem;
  st->beam_node = body->st_beam_node;
  st->beam_end  = body->st_beam_end;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsBodyComputeStresses(CmsBody body, CmsModel model, CmsReduction red)
{
  CmsBodyStressOptions *o  = &body->st_opts;
  CmsBodyStresses      *st = &body->st;
  CmsBodyModel          bm;
  CmsReductionModes     md;
  PetscInt              nm = 0, *modes, nneed = 0, *need = NULL, ntouch = 0, *touch, nk, nsolid = 0, nsolid_g;
  PetscBool             shells;
  PetscReal            *U, *leaf, *root, *ue, G[CMS_ELEM_MAX_NODES * CMS_ELEM_MAX_NODES * 3];
  PetscSF               sf;
  PetscLayout           layout;
  MPI_Datatype          dtype;

  PetscFunctionBeginUser;
  PetscCall(CmsBodyStressReset(body));
  if (!o->stress && !o->strain) PetscFunctionReturn(0);
  PetscCheck(body->nodes_done, body->comm, PETSC_ERR_ORDER, "call CmsBodyComputeNodes() first");
  if (!CMS_EVENT_STRESS) PetscCall(PetscLogEventRegister("CmsStress", CMS_REDUCTION_CLASSID, &CMS_EVENT_STRESS));
  PetscCall(PetscLogEventBegin(CMS_EVENT_STRESS, 0, 0, 0, 0));
  PetscCall(CmsBodyModelGet(model, &bm));
  PetscCall(CmsReductionGetModes(red, &md));
  PetscCall(PetscMalloc1(PetscMax(md.nf, 1), &modes));
  for (PetscInt j = 0; j < md.nf; j++)
    if (!o->enabled_only || md.enabled[j]) modes[nm++] = j;
  shells = (PetscBool)(o->stress && bm.el.nshells_global > 0);

  /* the global nodes of the local solid elements: the leaves of the reduction */
  for (PetscInt e = 0; e < bm.el.n; e++)
    if (IsSolid(bm.el.type[e]) || (shells && IsShell(bm.el.type[e]))) ntouch += bm.el.ptr[e + 1] - bm.el.ptr[e], nsolid++;
    else if (bm.el.type[e] == CMS_ELEM_BEAM2 && o->stress) nsolid++; /* beams give section forces */
  PetscCall(PetscMalloc1(PetscMax(ntouch, 1), &touch));
  ntouch = 0;
  for (PetscInt e = 0; e < bm.el.n; e++)
    if (IsSolid(bm.el.type[e]) || (shells && IsShell(bm.el.type[e])))
      for (PetscInt k = bm.el.ptr[e]; k < bm.el.ptr[e + 1]; k++) touch[ntouch++] = bm.el.node[k];
  PetscCall(PetscSortRemoveDupsInt(&ntouch, touch));
  PetscCallMPI(MPIU_Allreduce(&nsolid, &nsolid_g, 1, MPIU_INT, MPI_SUM, body->comm));
  if (!nsolid_g) PetscCall(PetscFPrintf(body->comm, PETSC_STDERR, "flexcms: warning: %s: the model has no solid elements%s; the stresses and strains are those of solid elements (shells and beams with -output_stress only): NaN at every node\n", o->stress ? "-output_stress" : "-output_strain", o->stress ? ", shells or beams" : ""));

  PetscCall(NeededEquations(&bm, &nneed, &need));
  PetscCall(GatherRows(md.Phi, nneed, need, nm, modes, &U));
  if (o->stress) PetscCall(BeamForces(body, &bm, nm, nneed, need, U));

  /* the reduction of the node sums onto the owners of the nodes */
  PetscCall(PetscLayoutCreate(body->comm, &layout));
  PetscCall(PetscLayoutSetLocalSize(layout, bm.nodes.n));
  PetscCall(PetscLayoutSetUp(layout));
  PetscCall(PetscSFCreate(body->comm, &sf));
  PetscCall(PetscSFSetGraphLayout(sf, layout, ntouch, NULL, PETSC_COPY_VALUES, touch));
  PetscCall(PetscLayoutDestroy(&layout));

  nk = body->nodes.nkeep;
  PetscCall(PetscMalloc1(PetscMax(nk, 1), &body->st_nelem));
  if (o->stress) {
    PetscCall(PetscMalloc1(PetscMax(nm * nk * 6, 1), &body->st_sigma));
    PetscCall(PetscMalloc1(PetscMax(nm * nk, 1), &body->st_vm));
  }
  if (o->strain) PetscCall(PetscMalloc1(PetscMax(nm * nk * 6, 1), &body->st_eps));
  if (shells) {
    PetscCall(PetscMalloc1(PetscMax(3 * nm * nk * 6, 1), &body->st_shell));
    PetscCall(PetscMalloc1(PetscMax(nk, 1), &body->st_nshell));
  }
  PetscCall(PetscMalloc1(PetscMax(PetscMin(nm, mode_block) * 6 * CMS_ELEM_MAX_NODES, 1), &ue));
  for (PetscInt j0 = 0; j0 < nm; j0 += mode_block) {
    /* per mode of the block: 6 stress and 6 strain sums, then the element count of the node;
       with shells per mode 3 x 6 fibre stress sums and their element count */
    const PetscInt nb = PetscMin(mode_block, nm - j0), off_sh = 12 * nb + 1, unit = off_sh + (shells ? 18 * nb + 1 : 0);

    PetscCall(PetscCalloc1(PetscMax(ntouch * unit, 1), &leaf));
    for (PetscInt e = 0; e < bm.el.n; e++) {
      PetscInt nen = bm.el.ptr[e + 1] - bm.el.ptr[e];
      if (shells && IsShell(bm.el.type[e])) {
        const CmsShellGroup *sg = &bm.parts.shell[bm.el.prop[e]];
        ElementDisplacements(&bm, e, nm, j0, nb, nneed, need, U, ue);
        for (PetscInt a = 0; a < nen; a++) {
          PetscInt s;
          (void)PetscFindInt(bm.el.node[bm.el.ptr[e] + a], ntouch, touch, &s);
          leaf[s * unit + off_sh + 18 * nb] += 1.0;
        }
        for (PetscInt j = 0; j < nb; j++) {
          PetscReal S[4 * 3 * 6];
          PetscCall(CmsElemShellNodalStress(bm.el.type[e], &bm.el.x[3 * bm.el.ptr[e]], &bm.parts.mat[sg->mat], &sg->sec, &ue[j * 6 * nen], S));
          for (PetscInt a = 0; a < nen; a++) {
            PetscInt s;
            (void)PetscFindInt(bm.el.node[bm.el.ptr[e] + a], ntouch, touch, &s);
            for (PetscInt f = 0; f < 3; f++)
              for (PetscInt c = 0; c < 6; c++) leaf[s * unit + off_sh + 18 * j + 6 * f + c] += S[(a * 3 + f) * 6 + c];
          }
        }
      } else if (IsSolid(bm.el.type[e])) {
        const CmsMaterial *mat = &bm.parts.mat[bm.el.prop[e]];
        PetscCall(CmsElemSolidNodalGradients(bm.el.type[e], &bm.el.x[3 * bm.el.ptr[e]], G));
        ElementDisplacements(&bm, e, nm, j0, nb, nneed, need, U, ue);
        for (PetscInt a = 0; a < nen; a++) {
          PetscInt   s;
          PetscReal *acc;
          (void)PetscFindInt(bm.el.node[bm.el.ptr[e] + a], ntouch, touch, &s);
          acc = &leaf[s * unit];
          for (PetscInt j = 0; j < nb; j++) {
            PetscReal eps[6], sig[6];
            CmsElemStrainFromGradients(nen, &G[a * nen * 3], &ue[j * 3 * nen], eps);
            CmsElemStressFromStrain(mat, eps, sig);
            for (PetscInt c = 0; c < 6; c++) {
              acc[12 * j + c] += sig[c];
              acc[12 * j + 6 + c] += eps[c];
            }
          }
          acc[12 * nb] += 1.0;
        }
      }
    }
    PetscCall(PetscCalloc1(PetscMax(bm.nodes.n * unit, 1), &root));
    PetscCallMPI(MPI_Type_contiguous((PetscMPIInt)unit, MPIU_REAL, &dtype));
    PetscCallMPI(MPI_Type_commit(&dtype));
    PetscCall(PetscSFReduceBegin(sf, dtype, leaf, root, MPI_SUM));
    PetscCall(PetscSFReduceEnd(sf, dtype, leaf, root, MPI_SUM));
    PetscCallMPI(MPI_Type_free(&dtype));
    PetscCall(PetscFree(leaf));
    /* the means at the written nodes */
    for (PetscInt i = 0; i < nk; i++) {
      const PetscReal *r = &root[body->nodes.keep[i] * unit], cnt = r[12 * nb];
      body->st_nelem[i]  = (PetscInt)cnt;
      for (PetscInt jj = 0; jj < nb; jj++) {
        const PetscInt j = j0 + jj;
        for (PetscInt c = 0; c < 6; c++) {
          if (o->stress) body->st_sigma[(j * nk + i) * 6 + c] = cnt > 0 ? r[12 * jj + c] / cnt : NAN;
          if (o->strain) body->st_eps[(j * nk + i) * 6 + c] = cnt > 0 ? r[12 * jj + 6 + c] / cnt : NAN;
        }
        if (o->stress) body->st_vm[j * nk + i] = cnt > 0 ? CmsElemVonMises(&body->st_sigma[(j * nk + i) * 6]) : NAN;
      }
      if (shells) {
        const PetscReal cs = r[off_sh + 18 * nb];
        body->st_nshell[i] = (PetscInt)cs;
        for (PetscInt jj = 0; jj < nb; jj++) {
          const PetscInt j = j0 + jj;
          for (PetscInt f = 0; f < 3; f++)
            for (PetscInt c = 0; c < 6; c++) body->st_shell[((f * nm + j) * nk + i) * 6 + c] = cs > 0 ? r[off_sh + 18 * jj + 6 * f + c] / cs : NAN;
          /* a node of shells only: the larger of the bottom and top von Mises */
          if (cnt == 0 && cs > 0) body->st_vm[j * nk + i] = PetscMax(CmsElemVonMises(&body->st_shell[((0 * nm + j) * nk + i) * 6]), CmsElemVonMises(&body->st_shell[((2 * nm + j) * nk + i) * 6]));
        }
      }
    }
    PetscCall(PetscFree(root));
  }
  PetscCall(PetscFree(ue));
  PetscCall(PetscSFDestroy(&sf));
  PetscCall(PetscFree(touch));
  PetscCall(PetscFree(U));
  PetscCall(PetscFree(need));
  body->st_modes   = modes;
  st->stress       = o->stress;
  st->strain       = o->strain;
  st->single       = o->single;
  st->enabled_only = o->enabled_only;
  st->ncomp        = o->ncomp;
  st->comp         = o->comp;
  st->nm           = nm;
  st->modes        = modes;
  st->nkeep        = body->nodes.nkeep;
  st->sigma        = body->st_sigma;
  st->eps          = body->st_eps;
  st->vm           = body->st_vm;
  st->nelem        = body->st_nelem;
  st->shells       = shells;
  st->shell        = body->st_shell;
  st->nshell       = body->st_nshell;
  PetscCall(PetscLogEventEnd(CMS_EVENT_STRESS, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}
