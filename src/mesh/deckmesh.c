/* A deck as the model: the CmsDeck of a Nastran or Abaqus file turned into the serial CmsMesh the
   model reads (solid, shell and beam elements, the deck's sets as groups) and into the model
   options the deck implies (materials per property, beam sections, shell groups with their
   thickness (PSHELL, *SHELL SECTION), RBE2/RBE3 as spiders, CONM2 as point
   masses, SPC/SPC1/GRID PS, *BOUNDARY as supports, ASET as the interface). The options are those a
   user would give for the same model from a Gmsh mesh; the model inserts them below the command
   line's (src/model/deckopts.c).

   Groups of the mesh: every set of the deck by its name (cms_deck.h: "pid:<PID>", "mat:<MID>",
   "spc:<SID>", "aset", "rbe2:<EID>", "rbe3:<EID>", "set1:<SID>"; Abaqus *NSET and *ELSET names,
   "section:<n>", "mat:<NAME>"), the property group of each element as its volume group (dim 3),
   shell group (dim 2) or beam group (dim 1), other sets as node sets (dim 0: no elements of their own, so
   that the model takes no node set for an unused surface); and the derived node groups the
   options refer to: "<source>/<components>" (the nodes a constraint source fixes in exactly those
   Nastran components: "spc:<SID>/123", "ps/123456", "boundary/123", "boundary:<step>/123"),
   "conm2:<EID>" (the node of a point mass) and "pid:<PID>/v<k>" (the beams of a property with
   its k-th orientation direction, when they have several). */
#include <stdarg.h>
#include "cms_deck.h"

#define MASK_ALL  63
#define MASK_TRAN 7

/* What each deck node is to the model. */
typedef struct {
  PetscInt *mesh;   /* [nnodes] index into the mesh nodes, -1: attached to no element */
  PetscBool *rot;   /* [nnodes] the node has rotational DOFs (beam node or spider node) */
  PetscInt *spider; /* [nnodes] RBE2 (0..nrbe2-1) or RBE3 (nrbe2 + k) whose independent node it is, -1 */
  PetscInt  nmesh;
} DeckRoles;

static PetscErrorCode Fail(const CmsDeck *d, CmsDeckSource src, const char fmt[], ...)
{
  char    where[PETSC_MAX_PATH_LEN + 32], msg[1024];
  va_list ap;

  PetscFunctionBeginUser;
  PetscCall(CmsDeckSourceString(d, src, where, sizeof(where)));
  va_start(ap, fmt);
  vsnprintf(msg, sizeof(msg), fmt, ap);
  va_end(ap);
  SETERRQ(PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s: %s", where, msg);
}

static PetscBool IsShell(CmsElemType t)
{
  return (PetscBool)(t == CMS_ELEM_TRI3 || t == CMS_ELEM_QUAD4);
}

/* The set of a property: "pid:<PID>" (Nastran), the section's ELSET (Abaqus). */
static PetscErrorCode PropSetName(const CmsDeck *d, PetscInt p, char name[], size_t len)
{
  PetscFunctionBeginUser;
  if (d->format == CMS_DECK_NASTRAN) PetscCall(PetscSNPrintf(name, len, "pid:%" PetscInt_FMT, d->props[p].id));
  else PetscCall(PetscStrncpy(name, d->props[p].name, len));
  PetscFunctionReturn(0);
}

static PetscErrorCode SpiderName(const CmsDeck *d, PetscInt s, char name[], size_t len)
{
  PetscFunctionBeginUser;
  if (s < d->nrbe2) PetscCall(PetscSNPrintf(name, len, "rbe2:%" PetscInt_FMT, d->rbe2[s].id));
  else PetscCall(PetscSNPrintf(name, len, "rbe3:%" PetscInt_FMT, d->rbe3[s - d->nrbe2].id));
  PetscFunctionReturn(0);
}

/* The weight groups of RBE3 e: its distinct (weight, translation components) pairs, by weight
   then components (*nd of them in wd[], md[] of length e->n); the RBE3's weight group k (its
   entries with that pair) is the mesh group "rbe3:<EID>/w<k+1>" when the RBE3 needs them (not one
   weight on all translations: Rbe3NeedsGroups). An entry's components are the translations of
   its Ci (rotations of a node of solid elements only are no DOF). */
static PetscInt Rbe3EntryMask(const CmsDeckRbe3 *e, PetscInt j)
{
  return e->comp[j] & MASK_TRAN;
}

static PetscErrorCode Rbe3WeightGroups(const CmsDeckRbe3 *e, PetscReal wd[], PetscInt md[], PetscInt *nd)
{
  PetscFunctionBeginUser;
  *nd = 0;
  for (PetscInt j = 0; j < e->n; j++) {
    PetscInt m = Rbe3EntryMask(e, j), k;
    for (k = 0; k < *nd; k++)
      if (wd[k] == e->w[j] && md[k] == m) break;
    if (k < *nd) continue;
    /* insert in order */
    for (k = *nd; k > 0 && (wd[k - 1] > e->w[j] || (wd[k - 1] == e->w[j] && md[k - 1] > m)); k--) {
      wd[k] = wd[k - 1];
      md[k] = md[k - 1];
    }
    wd[k] = e->w[j];
    md[k] = m;
    (*nd)++;
  }
  PetscFunctionReturn(0);
}

static PetscBool Rbe3NeedsGroups(PetscInt nd, const PetscInt md[])
{
  return (PetscBool)(nd > 1 || (nd == 1 && md[0] != MASK_TRAN));
}

/* Beams of one property share a section; the model also gives a beam group one orientation
   vector, so the beams of a property fall into classes of equal orientation direction (v
   normalized, within round-off): cls[b] for every beam b (index into deck->beams), ncls[p] per
   property. */
static PetscErrorCode BeamClasses(const CmsDeck *d, PetscInt cls[], PetscInt ncls[])
{
  PetscInt *rep, nrep = 0; /* the first beam of every class */

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(d->nbeams, 1), &rep));
  for (PetscInt p = 0; p < d->nprops; p++) ncls[p] = 0;
  for (PetscInt b = 0; b < d->nbeams; b++) {
    PetscInt  p = d->elem_prop[d->beams[b].elem];
    PetscReal u[3], nu = 0;
    for (PetscInt c = 0; c < 3; c++) nu += d->beams[b].v[c] * d->beams[b].v[c];
    for (PetscInt c = 0; c < 3; c++) u[c] = d->beams[b].v[c] / PetscSqrtReal(nu);
    cls[b] = -1;
    for (PetscInt j = 0; j < nrep && cls[b] < 0; j++) {
      const PetscReal *w  = d->beams[rep[j]].v;
      PetscReal        nw = 0, dot = 0, cr[3];
      if (d->elem_prop[d->beams[rep[j]].elem] != p) continue;
      for (PetscInt c = 0; c < 3; c++) nw += w[c] * w[c];
      nw = PetscSqrtReal(nw);
      for (PetscInt c = 0; c < 3; c++) dot += u[c] * w[c];
      cr[0] = u[1] * w[2] - u[2] * w[1];
      cr[1] = u[2] * w[0] - u[0] * w[2];
      cr[2] = u[0] * w[1] - u[1] * w[0];
      if (dot > 0 && PetscSqrtReal(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]) <= 1e-12 * nw) cls[b] = cls[rep[j]];
    }
    if (cls[b] < 0) {
      cls[b]      = ncls[p]++;
      rep[nrep++] = b;
    }
  }
  PetscCall(PetscFree(rep));
  PetscFunctionReturn(0);
}

/* The beam group of class k of property p: the property's set when it has one class, else
   "<set>/v<k+1>". */
static PetscErrorCode BeamGroupName(const CmsDeck *d, PetscInt p, PetscInt k, PetscInt ncls, char name[], size_t len)
{
  char base[CMS_NAME_LEN];

  PetscFunctionBeginUser;
  PetscCall(PropSetName(d, p, base, sizeof(base)));
  if (ncls > 1) PetscCall(PetscSNPrintf(name, len, "%s/v%" PetscInt_FMT, base, k + 1));
  else PetscCall(PetscStrncpy(name, base, len));
  PetscFunctionReturn(0);
}

static PetscErrorCode RolesDestroy(DeckRoles *r)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree3(r->mesh, r->rot, r->spider));
  PetscFunctionReturn(0);
}

/* The nodes of solid, shell and beam elements are the mesh's, in file order; shell and beam
   nodes carry rotations. */
static PetscErrorCode RolesCreate(const CmsDeck *d, DeckRoles *r)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMalloc3(PetscMax(d->nnodes, 1), &r->mesh, PetscMax(d->nnodes, 1), &r->rot, PetscMax(d->nnodes, 1), &r->spider));
  for (PetscInt n = 0; n < d->nnodes; n++) {
    r->mesh[n]   = -1;
    r->rot[n]    = PETSC_FALSE;
    r->spider[n] = -1;
  }
  for (PetscInt e = 0; e < d->nelems; e++) {
    for (PetscInt k = d->elem_ptr[e]; k < d->elem_ptr[e + 1]; k++) {
      r->mesh[d->elem_nodes[k]] = 0;
      if (d->elem_type[e] == CMS_ELEM_BEAM2 || IsShell(d->elem_type[e])) r->rot[d->elem_nodes[k]] = PETSC_TRUE;
    }
  }
  r->nmesh = 0;
  for (PetscInt n = 0; n < d->nnodes; n++)
    if (!r->mesh[n]) r->mesh[n] = r->nmesh++;
  for (PetscInt s = 0; s < d->nrbe2 + d->nrbe3; s++) {
    PetscInt      n   = s < d->nrbe2 ? d->rbe2[s].gn : d->rbe3[s - d->nrbe2].ref;
    CmsDeckSource src = s < d->nrbe2 ? d->rbe2[s].src : d->rbe3[s - d->nrbe2].src;
    if (r->spider[n] >= 0) {
      char           a[64];
      PetscErrorCode ierr;
      PetscCall(SpiderName(d, r->spider[n], a, sizeof(a)));
      ierr = Fail(d, src, "%s %" PetscInt_FMT ": node %" PetscInt_FMT " is already the independent (reference) node of %s; one node may carry one RBE2/RBE3 only", s < d->nrbe2 ? "RBE2" : "RBE3", s < d->nrbe2 ? d->rbe2[s].id : d->rbe3[s - d->nrbe2].id, d->node_id[n], a);
      PetscCall(RolesDestroy(r));
      PetscCall(ierr);
    }
    r->spider[n] = s;
    r->rot[n]    = PETSC_TRUE;
  }
  PetscFunctionReturn(0);
}

/* ---- Supports: per constraint source (Nastran: GRID PS, each SPC/SPC1 set id; Abaqus: the
   model data and each *STEP), the component mask of every node ---- */

typedef struct {
  PetscInt sid, step;
} DeckSource;

/* The distinct (sid, step) pairs of the constraint entries, sorted. */
static PetscErrorCode SupportSources(const CmsDeck *d, PetscInt *n, DeckSource **src)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(d->nspcs, 1), src));
  *n = 0;
  for (PetscInt i = 0; i < d->nspcs; i++) {
    PetscInt k;
    for (k = 0; k < *n; k++)
      if ((*src)[k].sid == d->spcs[i].sid && (*src)[k].step == d->spcs[i].step) break;
    if (k == *n) {
      (*src)[k].sid  = d->spcs[i].sid;
      (*src)[k].step = d->spcs[i].step;
      (*n)++;
    }
  }
  for (PetscInt i = 1; i < *n; i++)
    for (PetscInt j = i; j > 0 && ((*src)[j].sid < (*src)[j - 1].sid || ((*src)[j].sid == (*src)[j - 1].sid && (*src)[j].step < (*src)[j - 1].step)); j--) {
      DeckSource t  = (*src)[j];
      (*src)[j]     = (*src)[j - 1];
      (*src)[j - 1] = t;
    }
  PetscFunctionReturn(0);
}

static PetscErrorCode SourceName(const CmsDeck *d, DeckSource s, char name[], size_t len)
{
  PetscFunctionBeginUser;
  if (d->format == CMS_DECK_NASTRAN) {
    if (s.sid > 0) PetscCall(PetscSNPrintf(name, len, "spc:%" PetscInt_FMT, s.sid));
    else PetscCall(PetscStrncpy(name, "ps", len));
  } else if (s.step > 0) PetscCall(PetscSNPrintf(name, len, "boundary:%" PetscInt_FMT, s.step));
  else PetscCall(PetscStrncpy(name, "boundary", len));
  PetscFunctionReturn(0);
}

static PetscBool IsIdentity(const PetscReal T[9])
{
  for (PetscInt i = 0; i < 9; i++)
    if (T[i] != (i % 4 == 0 ? 1.0 : 0.0)) return PETSC_FALSE;
  return PETSC_TRUE;
}

/* The mask each node gets from source s, in the model's (basic) components: a node displaced in a
   rotated system (CD) may be constrained in whole triples only (all translations, all
   rotations: the same in any system); rotations of a node without rotational DOFs are dropped
   (they are no DOF of the model; Nastran's AUTOSPC constrains them too), counted in *ndropped. */
static PetscErrorCode SourceMasks(const CmsDeck *d, const DeckRoles *r, DeckSource s, PetscInt mask[], PetscInt *ndropped)
{
  PetscFunctionBeginUser;
  for (PetscInt n = 0; n < d->nnodes; n++) mask[n] = 0;
  *ndropped = 0;
  for (PetscInt i = 0; i < d->nspcs; i++) {
    const CmsDeckDof *e = &d->spcs[i];
    if (e->sid != s.sid || e->step != s.step) continue;
    if (d->node_T && !IsIdentity(&d->node_T[9 * e->node])) {
      PetscInt t = e->mask & MASK_TRAN, q = (e->mask >> 3) & MASK_TRAN;
      if ((t && t != MASK_TRAN) || (q && q != MASK_TRAN)) PetscCall(Fail(d, e->src, "node %" PetscInt_FMT ": components %" PetscInt_FMT " of a node with a rotated displacement system (CD %" PetscInt_FMT "): only whole triples (123, 456, 123456) are supported", d->node_id[e->node], e->mask, d->node_cd ? d->node_cd[e->node] : 0));
    }
    mask[e->node] |= e->mask;
  }
  for (PetscInt n = 0; n < d->nnodes; n++)
    if (mask[n] && !r->rot[n] && (mask[n] & ~MASK_TRAN)) {
      mask[n] &= MASK_TRAN;
      (*ndropped)++;
    }
  PetscFunctionReturn(0);
}

static void MaskDigits(PetscInt mask, char out[8])
{
  PetscInt k = 0;
  for (PetscInt c = 0; c < 6; c++)
    if (mask & (1 << c)) out[k++] = (char)('1' + c);
  out[k] = 0;
}

static void MaskComponents(PetscInt mask, char out[16])
{
  static const char *const names[6] = {"x", "y", "z", "rx", "ry", "rz"};
  out[0]                            = 0;
  for (PetscInt c = 0; c < 6; c++)
    if (mask & (1 << c)) strcat(out, names[c]);
}

/* ---- The mesh ---- */

static PetscErrorCode AddGroup(CmsMesh *mesh, PetscInt *cap, const char name[], PetscInt dim, PetscInt nn, const PetscInt nodes[], PetscInt ndropped)
{
  CmsGroup *g;

  PetscFunctionBeginUser;
  if (mesh->ngroups == *cap) {
    CmsGroup *ng;
    *cap = 2 * *cap + 16;
    PetscCall(PetscCalloc1(*cap, &ng));
    if (mesh->ngroups) PetscCall(PetscArraycpy(ng, mesh->groups, mesh->ngroups));
    PetscCall(PetscFree(mesh->groups));
    mesh->groups = ng;
  }
  g = &mesh->groups[mesh->ngroups++];
  PetscCall(PetscStrncpy(g->name, name, sizeof(g->name)));
  g->dim      = dim;
  g->tag      = mesh->ngroups;
  g->nnodes   = nn;
  g->ndropped = ndropped;
  PetscCall(PetscMalloc1(PetscMax(nn, 1), &g->nodes));
  if (nn) PetscCall(PetscArraycpy(g->nodes, nodes, nn));
  PetscCall(PetscSortRemoveDupsInt(&g->nnodes, g->nodes));
  PetscFunctionReturn(0);
}

static PetscErrorCode MeshGroups(const CmsDeck *d, const DeckRoles *r, const PetscInt cls[], const PetscInt ncls[], CmsMesh *mesh, PetscInt *prop_group, PetscInt *beam_group)
{
  PetscInt  cap = 0, *buf, nsrc;
  DeckSource *src;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(PetscMax(d->nnodes, 2 * d->nbeams), 1), &buf));
  for (PetscInt p = 0; p < d->nprops; p++) prop_group[p] = -1;
  for (PetscInt s = 0; s < d->nsets; s++) {
    const CmsDeckSet *set = &d->sets[s];
    PetscInt          nn = 0, dim = 0; /* a node set: no elements of its own */
    for (PetscInt k = 0; k < set->nnodes; k++)
      if (r->mesh[set->nodes[k]] >= 0) buf[nn++] = r->mesh[set->nodes[k]];
    for (PetscInt p = 0; p < d->nprops; p++) {
      char      name[CMS_NAME_LEN];
      PetscBool same;
      PetscCall(PropSetName(d, p, name, sizeof(name)));
      PetscCall(PetscStrcasecmp(name, set->name, &same));
      if (!same) continue;
      prop_group[p] = mesh->ngroups;
      dim           = d->props[p].type == CMS_DECK_PROP_BEAM ? 1 : (d->props[p].type == CMS_DECK_PROP_SHELL ? 2 : 3);
    }
    PetscCall(AddGroup(mesh, &cap, set->name, dim, nn, buf, set->nnodes - nn));
    if (d->format == CMS_DECK_NASTRAN && !strncmp(set->name, "set1:", 5)) { /* "set:<SID>" names it too */
      char alias[CMS_NAME_LEN];
      PetscCall(PetscSNPrintf(alias, sizeof(alias), "set:%s", set->name + 5));
      PetscCall(AddGroup(mesh, &cap, alias, 0, nn, buf, set->nnodes - nn));
    }
  }
  /* derived: the beams of a property by orientation class, when it has several */
  for (PetscInt b = 0; b < d->nbeams; b++) beam_group[b] = prop_group[d->elem_prop[d->beams[b].elem]];
  for (PetscInt p = 0; p < d->nprops; p++) {
    if (ncls[p] < 2) continue;
    if (prop_group[p] >= 0) mesh->groups[prop_group[p]].dim = 0;
    for (PetscInt k = 0; k < ncls[p]; k++) {
      char     name[CMS_NAME_LEN];
      PetscInt nn = 0;
      for (PetscInt b = 0; b < d->nbeams; b++)
        if (d->elem_prop[d->beams[b].elem] == p && cls[b] == k) {
          const PetscInt e = d->beams[b].elem;
          buf[nn++]        = r->mesh[d->elem_nodes[d->elem_ptr[e]]];
          buf[nn++]        = r->mesh[d->elem_nodes[d->elem_ptr[e] + 1]];
          beam_group[b]    = mesh->ngroups;
        }
      PetscCall(BeamGroupName(d, p, k, ncls[p], name, sizeof(name)));
      PetscCall(AddGroup(mesh, &cap, name, 1, nn, buf, 0));
    }
  }
  /* derived: the nodes of each constraint source by their component mask */
  PetscCall(SupportSources(d, &nsrc, &src));
  {
    PetscInt *mask, ndropped;
    PetscCall(PetscMalloc1(PetscMax(d->nnodes, 1), &mask));
    for (PetscInt k = 0; k < nsrc; k++) {
      char sname[64];
      PetscErrorCode ierr;
      PetscCall(SourceName(d, src[k], sname, sizeof(sname)));
      ierr = SourceMasks(d, r, src[k], mask, &ndropped);
      if (ierr) {
        PetscCall(PetscFree(mask));
        PetscCall(PetscFree(src));
        PetscCall(PetscFree(buf));
      }
      PetscCall(ierr);
      for (PetscInt m = 1; m <= MASK_ALL; m++) {
        PetscInt nn = 0;
        for (PetscInt n = 0; n < d->nnodes; n++)
          if (mask[n] == m && r->mesh[n] >= 0 && r->spider[n] < 0) buf[nn++] = r->mesh[n];
        if (nn) {
          char name[CMS_NAME_LEN], dig[8];
          MaskDigits(m, dig);
          PetscCall(PetscSNPrintf(name, sizeof(name), "%s/%s", sname, dig));
          PetscCall(AddGroup(mesh, &cap, name, 0, nn, buf, 0));
        }
      }
    }
    PetscCall(PetscFree(mask));
  }
  PetscCall(PetscFree(src));
  /* derived: the weight groups of the RBE3s with unequal weights */
  for (PetscInt i = 0; i < d->nrbe3; i++) {
    const CmsDeckRbe3 *e = &d->rbe3[i];
    PetscReal         *wd;
    PetscInt           nd, *md;
    PetscCall(PetscMalloc2(e->n, &wd, e->n, &md));
    PetscCall(Rbe3WeightGroups(e, wd, md, &nd));
    for (PetscInt k = 0; k < nd && Rbe3NeedsGroups(nd, md); k++) {
      char     name[CMS_NAME_LEN];
      PetscInt nn = 0;
      for (PetscInt j = 0; j < e->n; j++)
        if (e->w[j] == wd[k] && Rbe3EntryMask(e, j) == md[k] && r->mesh[e->nodes[j]] >= 0) buf[nn++] = r->mesh[e->nodes[j]];
      PetscCall(PetscSNPrintf(name, sizeof(name), "rbe3:%" PetscInt_FMT "/w%" PetscInt_FMT, e->id, k + 1));
      PetscCall(AddGroup(mesh, &cap, name, 0, nn, buf, 0));
    }
    PetscCall(PetscFree2(wd, md));
  }
  for (PetscInt q = 0; q < d->nmasses; q++) {
    PetscInt n = d->masses[q].node;
    if (r->mesh[n] >= 0 && r->spider[n] < 0) {
      char name[64];
      PetscCall(PetscSNPrintf(name, sizeof(name), "conm2:%" PetscInt_FMT, d->masses[q].id));
      PetscCall(AddGroup(mesh, &cap, name, 0, 1, &r->mesh[n], 0));
    }
  }
  PetscCall(PetscFree(buf));
  PetscFunctionReturn(0);
}

/* Whether the mesh reader was asked for the group (opts' beam or shell groups). */
static PetscErrorCode Requested(PetscInt n, const char *const names[], const char group[], PetscBool *requested)
{
  PetscFunctionBeginUser;
  *requested = PETSC_FALSE;
  for (PetscInt b = 0; b < n && !*requested; b++) PetscCall(PetscStrcmp(names[b], group, requested));
  PetscFunctionReturn(0);
}

/* Solids in Gmsh node order; beams of the requested beam groups; shells (CQUAD4, CTRIA3, S3, S4,
   S4R: corner nodes in the card's cyclic order, which is Gmsh's) of the requested shell groups. */
static PetscErrorCode MeshElements(const CmsDeck *d, const DeckRoles *r, const CmsMeshReadOptions *opts, const PetscInt prop_group[], const PetscInt beam_group[], CmsMesh *mesh)
{
  PetscInt ns = 0, nl = 0, nsn = 0, nb = 0, nq = 0;

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < d->nelems; e++) {
    if (d->elem_type[e] == CMS_ELEM_BEAM2) nl++;
    else if (IsShell(d->elem_type[e])) nq++;
    else {
      ns++;
      nsn += d->elem_ptr[e + 1] - d->elem_ptr[e];
    }
  }
  PetscCall(PetscMalloc1(PetscMax(ns, 1), &mesh->elem_type));
  PetscCall(PetscMalloc1(ns + 1, &mesh->elem_ptr));
  PetscCall(PetscMalloc1(PetscMax(nsn, 1), &mesh->elem_nodes));
  PetscCall(PetscMalloc1(PetscMax(ns, 1), &mesh->elem_ids));
  PetscCall(PetscMalloc1(PetscMax(ns, 1), &mesh->elem_group));
  PetscCall(PetscMalloc1(PetscMax(2 * nl, 1), &mesh->line_nodes));
  PetscCall(PetscMalloc1(PetscMax(nl, 1), &mesh->line_group));
  PetscCall(PetscMalloc1(PetscMax(nl, 1), &mesh->line_ids));
  PetscCall(PetscMalloc1(PetscMax(nq, 1), &mesh->shell_type));
  PetscCall(PetscMalloc1(PetscMax(4 * nq, 1), &mesh->shell_nodes));
  PetscCall(PetscMalloc1(PetscMax(nq, 1), &mesh->shell_group));
  PetscCall(PetscMalloc1(PetscMax(nq, 1), &mesh->shell_ids));
  mesh->elem_ptr[0] = 0;
  for (PetscInt e = 0; e < d->nelems; e++) {
    PetscInt  g = prop_group[d->elem_prop[e]];
    PetscBool requested;
    PetscCheck(g >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "element %" PetscInt_FMT ": its property has no set", d->elem_id[e]);
    if (d->elem_type[e] == CMS_ELEM_BEAM2) {
      PetscCheck(nb < d->nbeams && d->beams[nb].elem == e, PETSC_COMM_SELF, PETSC_ERR_PLIB, "beam %" PetscInt_FMT ": no orientation record", d->elem_id[e]);
      g = beam_group[nb++];
      PetscCall(Requested(opts ? opts->nbeam : 0, opts ? opts->beam_groups : NULL, mesh->groups[g].name, &requested));
      if (!requested) PetscCall(Fail(d, d->elem_src[e], "%s %" PetscInt_FMT ": beam group \"%s\" is not among the beam groups (-beams)", CmsDeckElemKindNames[d->elem_kind[e]], d->elem_id[e], mesh->groups[g].name));
      mesh->line_nodes[2 * mesh->nlines]     = r->mesh[d->elem_nodes[d->elem_ptr[e]]];
      mesh->line_nodes[2 * mesh->nlines + 1] = r->mesh[d->elem_nodes[d->elem_ptr[e] + 1]];
      mesh->line_group[mesh->nlines]         = g;
      mesh->line_ids[mesh->nlines++]         = d->elem_id[e];
      continue;
    }
    if (IsShell(d->elem_type[e])) {
      const PetscInt k = mesh->nshells++, nen = d->elem_ptr[e + 1] - d->elem_ptr[e];
      PetscCall(Requested(opts ? opts->nshell : 0, opts ? opts->shell_groups : NULL, mesh->groups[g].name, &requested));
      if (!requested) PetscCall(Fail(d, d->elem_src[e], "%s %" PetscInt_FMT ": shell group \"%s\" is not among the shell groups (-shells)", CmsDeckElemKindNames[d->elem_kind[e]], d->elem_id[e], mesh->groups[g].name));
      mesh->shell_type[k] = d->elem_type[e];
      for (PetscInt a = 0; a < 4; a++) mesh->shell_nodes[4 * k + a] = a < nen ? r->mesh[d->elem_nodes[d->elem_ptr[e] + a]] : -1;
      mesh->shell_group[k] = g;
      mesh->shell_ids[k]   = d->elem_id[e];
      continue;
    }
    {
      PetscInt k = mesh->nelems++;
      mesh->elem_type[k]    = d->elem_type[e];
      mesh->elem_ids[k]     = d->elem_id[e];
      mesh->elem_group[k]   = g;
      mesh->elem_ptr[k + 1] = mesh->elem_ptr[k] + d->elem_ptr[e + 1] - d->elem_ptr[e];
      for (PetscInt j = d->elem_ptr[e]; j < d->elem_ptr[e + 1]; j++) mesh->elem_nodes[mesh->elem_ptr[k] + j - d->elem_ptr[e]] = r->mesh[d->elem_nodes[j]];
    }
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode DeckToMesh(const CmsDeck *d, const DeckRoles *r, const CmsMeshReadOptions *opts, CmsMesh *mesh)
{
  PetscInt      *prop_group, *ncls, *cls, *beam_group;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCheck(r->nmesh > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s: the deck has no solid, shell or beam elements", d->files[0]);
  mesh->nnodes = r->nmesh;
  PetscCall(PetscMalloc1(r->nmesh, &mesh->node_ids));
  PetscCall(PetscMalloc1(3 * r->nmesh, &mesh->coords));
  for (PetscInt n = 0; n < d->nnodes; n++)
    if (r->mesh[n] >= 0) {
      mesh->node_ids[r->mesh[n]] = d->node_id[n];
      for (PetscInt c = 0; c < 3; c++) mesh->coords[3 * r->mesh[n] + c] = d->node_x[3 * n + c];
    }
  PetscCall(PetscMalloc4(PetscMax(d->nprops, 1), &prop_group, PetscMax(d->nprops, 1), &ncls, PetscMax(d->nbeams, 1), &cls, PetscMax(d->nbeams, 1), &beam_group));
  ierr = BeamClasses(d, cls, ncls);
  if (!ierr) ierr = MeshGroups(d, r, cls, ncls, mesh, prop_group, beam_group);
  if (!ierr) ierr = MeshElements(d, r, opts, prop_group, beam_group, mesh);
  PetscCall(PetscFree4(prop_group, ncls, cls, beam_group));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckToMesh(const CmsDeck *deck, const CmsMeshReadOptions *opts, CmsMesh *mesh)
{
  DeckRoles      r;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(mesh, sizeof(*mesh)));
  PetscCall(RolesCreate(deck, &r));
  ierr = DeckToMesh(deck, &r, opts, mesh);
  PetscCall(RolesDestroy(&r));
  if (ierr) PetscCall(CmsMeshDestroy(mesh));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* ---- The model options ---- */

typedef struct {
  char  *s;
  size_t len, cap;
} Text;

static PetscErrorCode TextAdd(Text *t, const char fmt[], ...)
{
  va_list ap;
  int     n;

  PetscFunctionBeginUser;
  va_start(ap, fmt);
  n = vsnprintf(NULL, 0, fmt, ap);
  va_end(ap);
  if (t->len + (size_t)n + 1 > t->cap) {
    char  *ns;
    size_t cap = 2 * (t->len + (size_t)n + 1) + 256;
    PetscCall(PetscMalloc1(cap, &ns));
    if (t->len) PetscCall(PetscMemcpy(ns, t->s, t->len));
    PetscCall(PetscFree(t->s));
    t->s   = ns;
    t->cap = cap;
  }
  va_start(ap, fmt);
  vsnprintf(t->s + t->len, t->cap - t->len, fmt, ap);
  va_end(ap);
  t->len += (size_t)n;
  PetscFunctionReturn(0);
}

/* The option-name form of a group name (the model's: CmsOptionName). */
static const char *On(const char name[], char buf[CMS_NAME_LEN])
{
  CmsOptionName(name, buf, CMS_NAME_LEN);
  return buf;
}

/* Material of property p as -material_<group>_{E,nu,rho} of its group g. */
static PetscErrorCode MaterialOptions(const CmsDeck *d, PetscInt p, const char g[], PetscReal wtmass, Text *o)
{
  const CmsDeckProp *pr = &d->props[p];
  const CmsDeckMat  *m;
  char               on[CMS_NAME_LEN];

  PetscFunctionBeginUser;
  PetscCheck(pr->mat >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "property %" PetscInt_FMT " without material", pr->id);
  m = &d->mats[pr->mat];
  if (!m->consistent) PetscCall(Fail(d, m->src, "material %" PetscInt_FMT ": E = %g, G = %g and nu = %g disagree (G != E/(2(1+nu)) by more than 1%%); an isotropic solid takes two of them: give E and nu", m->id, (double)m->E, (double)m->G, (double)m->nu));
  On(g, on);
  PetscCall(TextAdd(o, "-material_%s_E %.17g\n-material_%s_nu %.17g\n-material_%s_rho %.17g\n", on, (double)m->E, on, (double)m->nu, on, (double)(m->rho * wtmass)));
  PetscFunctionReturn(0);
}

/* Beam section (PBAR, PBEAM) and orientation vector (as given on the class's first element: the
   model normalizes it) of class k of property p, with its material. */
static PetscErrorCode BeamOptions(const CmsDeck *d, PetscInt p, PetscInt k, PetscInt ncls, const PetscInt cls[], PetscReal wtmass, Text *o, Text *beams)
{
  const CmsDeckProp *pr = &d->props[p];
  char               g[CMS_NAME_LEN], on[CMS_NAME_LEN];
  PetscInt           first = -1;

  PetscFunctionBeginUser;
  if (pr->nsm != 0) PetscCall(Fail(d, pr->src, "%s %" PetscInt_FMT ": non-structural mass NSM = %g is not supported (give it as CONM2 point masses)", pr->card, pr->id, (double)pr->nsm));
  for (PetscInt b = 0; b < d->nbeams && first < 0; b++)
    if (d->elem_prop[d->beams[b].elem] == p && cls[b] == k) first = b;
  PetscCall(BeamGroupName(d, p, k, ncls, g, sizeof(g)));
  On(g, on);
  PetscCall(TextAdd(beams, "%s%s", beams->len ? "," : "", g));
  PetscCall(MaterialOptions(d, p, g, wtmass, o));
  /* PBAR I1 bends in the element's x-y plane (about z): the model's Iz; I2 is Iy */
  PetscCall(TextAdd(o, "-beam_%s_A %.17g\n-beam_%s_Iy %.17g\n-beam_%s_Iz %.17g\n-beam_%s_J %.17g\n", on, (double)pr->A, on, (double)pr->I2, on, (double)pr->I1, on, (double)pr->J));
  if (pr->K1 > 0) PetscCall(TextAdd(o, "-beam_%s_ky %.17g\n", on, (double)pr->K1));
  if (pr->K2 > 0) PetscCall(TextAdd(o, "-beam_%s_kz %.17g\n", on, (double)pr->K2));
  if (first >= 0) PetscCall(TextAdd(o, "-beam_%s_v %.17g,%.17g,%.17g\n", on, (double)d->beams[first].v[0], (double)d->beams[first].v[1], (double)d->beams[first].v[2]));
  PetscFunctionReturn(0);
}

/* Shell section (PSHELL, *SHELL SECTION) of property p as -shell_<group>_t with its material.
   flexcms' shell is a homogeneous isotropic Kirchhoff shell: one material for membrane and
   bending (PSHELL MID2 = MID1), the plate's own bending stiffness (12I/T^3 = 1), no offset, no
   non-structural mass. MID3 (transverse shear) blank is Nastran's thin plate, the same model;
   MID3 = MID1 adds Nastran's transverse shear flexibility, which flexcms does not model (a note:
   the difference is of order (t/L)^2). */
static PetscErrorCode ShellOptions(const CmsDeck *d, PetscInt p, PetscReal wtmass, Text *o, Text *shells, PetscBool *shear)
{
  const CmsDeckProp *pr = &d->props[p];
  char               g[CMS_NAME_LEN], on[CMS_NAME_LEN];

  PetscFunctionBeginUser;
  if (d->format == CMS_DECK_NASTRAN) {
    if (pr->mid < 0) PetscCall(Fail(d, pr->src, "%s %" PetscInt_FMT ": MID1 is blank (a plate without membrane stiffness), which is not supported: give MID1 = MID2", pr->card, pr->id));
    if (pr->mid2 < 0) PetscCall(Fail(d, pr->src, "%s %" PetscInt_FMT ": MID2 is blank (a membrane without bending stiffness), which is not supported: give MID2 = MID1", pr->card, pr->id));
    if (pr->mid2 != pr->mid) PetscCall(Fail(d, pr->src, "%s %" PetscInt_FMT ": MID2 = %" PetscInt_FMT " differs from MID1 = %" PetscInt_FMT "; only one material for membrane and bending (MID2 = MID1) is supported", pr->card, pr->id, pr->mid2, pr->mid));
    if (pr->bend_ratio != 1.0) PetscCall(Fail(d, pr->src, "%s %" PetscInt_FMT ": 12I/T^3 = %g; only the homogeneous plate's 1.0 (blank) is supported", pr->card, pr->id, (double)pr->bend_ratio));
    if (pr->mid3 >= 0 && pr->mid3 != pr->mid) PetscCall(Fail(d, pr->src, "%s %" PetscInt_FMT ": MID3 = %" PetscInt_FMT " differs from MID1 = %" PetscInt_FMT "; the transverse shear material must be blank or MID1 (flexcms' shells are Kirchhoff shells without transverse shear flexibility)", pr->card, pr->id, pr->mid3, pr->mid));
    if (PetscAbsReal(pr->ts_t - 5.0 / 6.0) > 1e-5) PetscCall(Fail(d, pr->src, "%s %" PetscInt_FMT ": TS/T = %g; only the default 0.833333 (blank) is supported", pr->card, pr->id, (double)pr->ts_t));
    if (pr->mid3 >= 0) *shear = PETSC_TRUE;
  } else *shear = PETSC_TRUE; /* Abaqus' S3, S4, S4R are shear-flexible shells */
  if (pr->nsm != 0) PetscCall(Fail(d, pr->src, "%s %" PetscInt_FMT ": non-structural mass NSM = %g is not supported (give it as CONM2 point masses or in the density)", pr->card, pr->id, (double)pr->nsm));
  PetscCall(PropSetName(d, p, g, sizeof(g)));
  On(g, on);
  PetscCall(TextAdd(shells, "%s%s", shells->len ? "," : "", g));
  PetscCall(TextAdd(o, "-shell_%s_t %.17g\n", on, (double)pr->t));
  PetscCall(MaterialOptions(d, p, g, wtmass, o));
  PetscFunctionReturn(0);
}

/* RBE2 s (all dependents follow the independent node rigidly) or RBE3 (the reference node moves
   with the weighted least-squares fit of the nodes' translations) as a spider; an RBE3 with
   unequal weights or components Ci other than 123 gets its weight groups (one per distinct
   weight and component set; a node listed in several groups weighs their sum in each component,
   as in the least-squares sum over the card's entries). */
static PetscErrorCode SpiderOptions(const CmsDeck *d, const DeckRoles *r, PetscInt s, Text *o, Text *spiders)
{
  char          g[64], on[CMS_NAME_LEN];
  PetscInt      n;
  CmsDeckSource src;

  PetscFunctionBeginUser;
  PetscCall(SpiderName(d, s, g, sizeof(g)));
  On(g, on);
  if (s < d->nrbe2) {
    const CmsDeckRbe2 *e = &d->rbe2[s];
    n                    = e->gn;
    src                  = e->src;
    for (PetscInt k = 0; k < e->ndep; k++) {
      PetscInt need = r->rot[e->dep[k]] ? MASK_ALL : MASK_TRAN;
      if ((e->cm & need) != need) PetscCall(Fail(d, src, "RBE2 %" PetscInt_FMT ": CM = %" PetscInt_FMT " leaves components of dependent node %" PetscInt_FMT " free; only rigid ties of every DOF of the dependent nodes are supported (CM 123456, or 123 for nodes of solid elements only)", e->id, e->cm, d->node_id[e->dep[k]]));
    }
    PetscCall(TextAdd(spiders, "%s%s:rbe2", spiders->len ? "," : "", g));
  } else {
    const CmsDeckRbe3 *e = &d->rbe3[s - d->nrbe2];
    n                    = e->ref;
    src                  = e->src;
    if (e->refc != MASK_ALL) PetscCall(Fail(d, src, "RBE3 %" PetscInt_FMT ": REFC = %" PetscInt_FMT "; only REFC 123456 is supported", e->id, e->refc));
    for (PetscInt k = 0; k < e->n; k++) {
      PetscInt c = e->comp[k] & (r->rot[e->nodes[k]] ? MASK_ALL : MASK_TRAN);
      char dig[8];
      MaskDigits(e->comp[k], dig);
      if (c & ~MASK_TRAN) PetscCall(Fail(d, src, "RBE3 %" PetscInt_FMT ": components %s of node %" PetscInt_FMT "; rotations (4, 5, 6) of the weighted nodes are not supported, only translations (Ci of digits 1-3)", e->id, dig, d->node_id[e->nodes[k]]));
      if (!c) PetscCall(Fail(d, src, "RBE3 %" PetscInt_FMT ": components %s of node %" PetscInt_FMT ", a node of solid elements only, name no translation (its rotations are no DOF)", e->id, dig, d->node_id[e->nodes[k]]));
    }
    PetscCall(TextAdd(spiders, "%s%s:rbe3", spiders->len ? "," : "", g));
    {
      PetscReal *wd;
      PetscInt   nd, *md;
      PetscCall(PetscMalloc2(e->n, &wd, e->n, &md));
      PetscCall(Rbe3WeightGroups(e, wd, md, &nd));
      if (Rbe3NeedsGroups(nd, md)) {
        PetscCall(TextAdd(o, "-spider_%s_weights ", on));
        for (PetscInt k = 0; k < nd; k++) {
          char comps[8] = "";
          if (md[k] != MASK_TRAN)
            for (PetscInt c = 0, l = 0; c < 3; c++)
              if (md[k] & (1 << c)) comps[l++] = "xyz"[c], comps[l] = 0;
          PetscCall(TextAdd(o, "%s%s/w%" PetscInt_FMT ":%.17g%s%s%s", k ? "," : "", g, k + 1, (double)wd[k], comps[0] ? ":" : "", comps, k + 1 < nd ? "" : "\n"));
        }
      }
      PetscCall(PetscFree2(wd, md));
    }
  }
  if (r->mesh[n] >= 0) PetscCall(TextAdd(o, "-spider_%s_node %" PetscInt_FMT "\n", on, d->node_id[n]));
  else PetscCall(TextAdd(o, "-spider_%s_point %.17g,%.17g,%.17g\n", on, (double)d->node_x[3 * n], (double)d->node_x[3 * n + 1], (double)d->node_x[3 * n + 2]));
  PetscFunctionReturn(0);
}

/* CONM2 q as a point mass on its node (or on the spider of which the node is the independent node),
   its mass centre at the card's offset, rigidly tied to the node. */
static PetscErrorCode MassOptions(const CmsDeck *d, const DeckRoles *r, PetscInt q, PetscReal wtmass, Text *o, Text *pms)
{
  const CmsDeckMass *m = &d->masses[q];
  char               g[64], on[CMS_NAME_LEN];
  PetscBool          inertia = PETSC_FALSE, offset = PETSC_FALSE;

  PetscFunctionBeginUser;
  for (PetscInt c = 0; c < 3; c++) offset = (PetscBool)(offset || m->offset[c] != 0);
  for (PetscInt k = 0; k < 9; k++) inertia = (PetscBool)(inertia || m->inertia[k] != 0);
  if (r->spider[m->node] >= 0) PetscCall(SpiderName(d, r->spider[m->node], g, sizeof(g)));
  else if (r->mesh[m->node] >= 0) PetscCall(PetscSNPrintf(g, sizeof(g), "conm2:%" PetscInt_FMT, m->id));
  else PetscCall(Fail(d, m->src, "CONM2 %" PetscInt_FMT ": node %" PetscInt_FMT " belongs to no element and is no RBE2/RBE3 independent node, so the mass would act on nothing", m->id, d->node_id[m->node]));
  if (inertia && !r->rot[m->node]) PetscCall(Fail(d, m->src, "CONM2 %" PetscInt_FMT ": rotary inertia on node %" PetscInt_FMT ", which has no rotational DOF (a node of solid elements only); put the mass on an RBE2/RBE3 independent node or a beam node", m->id, d->node_id[m->node]));
  if (offset && !r->rot[m->node]) PetscCall(Fail(d, m->src, "CONM2 %" PetscInt_FMT ": the mass centre is offset from node %" PetscInt_FMT " (X1, X2, X3 = %g, %g, %g), which has no rotational DOF to carry it (a node of solid elements only); put the mass on an RBE2/RBE3 independent node, a beam or a shell node", m->id, d->node_id[m->node], (double)m->x_card[0], (double)m->x_card[1], (double)m->x_card[2]));
  On(g, on);
  PetscCall(TextAdd(pms, "%s%s", pms->len ? "," : "", g));
  PetscCall(TextAdd(o, "-pointmass_%s_m %.17g\n", on, (double)(m->m * wtmass)));
  /* the model's options: the offset of the mass centre from the node in basic axes; the inertia
     tensor entries Ixx, Iyy, Izz, Ixy, Iyz, Ixz about the mass centre (basic axes) */
  if (offset) PetscCall(TextAdd(o, "-pointmass_%s_offset %.17g,%.17g,%.17g\n", on, (double)m->offset[0], (double)m->offset[1], (double)m->offset[2]));
  if (inertia) PetscCall(TextAdd(o, "-pointmass_%s_inertia %.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", on, (double)(wtmass * m->inertia[0]), (double)(wtmass * m->inertia[4]), (double)(wtmass * m->inertia[8]), (double)(wtmass * m->inertia[1]), (double)(wtmass * m->inertia[5]), (double)(wtmass * m->inertia[2])));
  PetscFunctionReturn(0);
}

/* Which constraint sources apply: Nastran GRID PS always, and one SPC set (spc_sid >= 0: that one,
   0 none; else the case control's SPC = n; else the only one); Abaqus the model data and the
   first step. */
static PetscErrorCode SourceApplies(const CmsDeck *d, DeckSource s, PetscInt sid, PetscBool *applies)
{
  PetscFunctionBeginUser;
  if (d->format == CMS_DECK_NASTRAN) *applies = (PetscBool)(s.sid == 0 || s.sid == sid);
  else *applies = (PetscBool)(s.step <= 1);
  PetscFunctionReturn(0);
}

static PetscErrorCode SupportOptions(const CmsDeck *d, const DeckRoles *r, PetscInt spc_sid, Text *fix, Text *notes)
{
  PetscInt    nsrc, sid = -1, nsid = 0, *mask = NULL;
  DeckSource *src;

  PetscFunctionBeginUser;
  PetscCheck(d->format == CMS_DECK_NASTRAN || spc_sid < 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-deck_spc applies to Nastran decks; %s is an Abaqus input file (its *BOUNDARY apply)", d->files[0]);
  PetscCall(SupportSources(d, &nsrc, &src));
  for (PetscInt k = 0; k < nsrc; k++)
    if (src[k].sid > 0) {
      nsid++;
      if (sid < 0) sid = src[k].sid;
    }
  if (d->format == CMS_DECK_NASTRAN) {
    const char *why = "";
    if (spc_sid >= 0) {
      sid = spc_sid;
      why = "-deck_spc";
    } else if (d->case_spc >= 0) {
      sid = d->case_spc;
      why = "case control SPC";
    } else if (nsid == 1) why = "the only SPC set";
    else if (nsid > 1) {
      char list[256] = "";
      for (PetscInt k = 0; k < nsrc; k++)
        if (src[k].sid > 0) {
          char b[32];
          PetscCall(PetscSNPrintf(b, sizeof(b), "%s%" PetscInt_FMT, list[0] ? ", " : "", src[k].sid));
          PetscCall(PetscStrlcat(list, b, sizeof(list)));
        }
      PetscCall(PetscFree(src));
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s: SPC sets %s and no case control SPC = n: choose one with -deck_spc <SID> (0: none)", d->files[0], list);
    }
    if (sid > 0) {
      PetscBool found = PETSC_FALSE;
      for (PetscInt k = 0; k < nsrc; k++) found = (PetscBool)(found || src[k].sid == sid);
      if (!found) {
        PetscInt set;
        char     name[64];
        PetscCall(PetscSNPrintf(name, sizeof(name), "spc:%" PetscInt_FMT, sid));
        PetscCall(CmsDeckFindSet(d, name, &set));
        PetscCall(PetscFree(src));
        SETERRQ(PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s: SPC set %" PetscInt_FMT " (%s) %s", d->files[0], sid, why, set >= 0 ? "is an SPCADD combination, which is not supported as the applied set: choose one of its SPC/SPC1 sets with -deck_spc" : "has no SPC or SPC1 entries");
      }
      PetscCall(TextAdd(notes, "supports: SPC set %" PetscInt_FMT " (%s)", sid, why));
    } else PetscCall(TextAdd(notes, "supports: no SPC set%s", spc_sid == 0 ? " (-deck_spc 0)" : ""));
    if (nsid > 1 || (nsid == 1 && sid <= 0)) PetscCall(TextAdd(notes, "; SPC sets not applied: %" PetscInt_FMT, nsid - (sid > 0)));
  } else PetscCall(TextAdd(notes, "supports: *BOUNDARY of the model data%s", d->nsteps ? " and of the first *STEP" : ""));
  PetscCall(PetscMalloc1(PetscMax(d->nnodes, 1), &mask));
  for (PetscInt k = 0; k < nsrc; k++) {
    PetscBool      applies;
    PetscInt       ndropped, nfree = 0;
    char           sname[64];
    PetscErrorCode ierr;
    PetscCall(SourceApplies(d, src[k], sid, &applies));
    PetscCall(SourceName(d, src[k], sname, sizeof(sname)));
    if (!applies) {
      if (d->format == CMS_DECK_ABAQUS) PetscCall(TextAdd(notes, "; *BOUNDARY of *STEP %" PetscInt_FMT " not applied (the first step's are)", src[k].step));
      continue;
    }
    ierr = SourceMasks(d, r, src[k], mask, &ndropped);
    if (ierr) PetscCall(PetscFree(mask));
    if (ierr) PetscCall(PetscFree(src));
    PetscCall(ierr);
    for (PetscInt m = 1; m <= MASK_ALL; m++) {
      PetscInt nn = 0;
      for (PetscInt n = 0; n < d->nnodes; n++)
        if (mask[n] == m && r->mesh[n] >= 0 && r->spider[n] < 0) nn++;
      if (nn) {
        char dig[8], comps[16];
        MaskDigits(m, dig);
        MaskComponents(m, comps);
        PetscCall(TextAdd(fix, "%s%s/%s:%s", fix->len ? "," : "", sname, dig, comps));
      }
    }
    for (PetscInt n = 0; n < d->nnodes; n++) {
      if (!mask[n]) continue;
      if (r->spider[n] >= 0) {
        char g[64], comps[16];
        PetscCall(SpiderName(d, r->spider[n], g, sizeof(g)));
        MaskComponents(mask[n], comps);
        PetscCall(TextAdd(fix, "%s%s:%s", fix->len ? "," : "", g, comps));
      } else if (r->mesh[n] < 0) nfree++;
    }
    if (ndropped) PetscCall(TextAdd(notes, "; %s: rotations of %" PetscInt_FMT " node(s) of solid elements only are no DOF (not constrained)", sname, ndropped));
    if (nfree) PetscCall(TextAdd(notes, "; %s: %" PetscInt_FMT " constrained node(s) attached to no element (no DOF)", sname, nfree));
  }
  PetscCall(TextAdd(notes, "\n"));
  PetscCall(PetscFree(mask));
  PetscCall(PetscFree(src));
  PetscFunctionReturn(0);
}

/* ASET/ASET1 as the interface: every DOF of a node is a boundary DOF in the model, so an entry
   must name all of the node's components. */
static PetscErrorCode InterfaceOptions(const CmsDeck *d, const DeckRoles *r, Text *iface, Text *notes)
{
  PetscBool plain = PETSC_FALSE;
  PetscInt  nfree = 0, *mask;

  PetscFunctionBeginUser;
  if (!d->nasets) PetscFunctionReturn(0);
  PetscCall(PetscCalloc1(PetscMax(d->nnodes, 1), &mask));
  for (PetscInt i = 0; i < d->nasets; i++) mask[d->asets[i].node] |= d->asets[i].mask;
  for (PetscInt i = 0; i < d->nasets; i++) {
    PetscInt n = d->asets[i].node, need = r->rot[n] ? MASK_ALL : MASK_TRAN;
    if ((mask[n] & need) != need) {
      PetscErrorCode ierr = Fail(d, d->asets[i].src, "node %" PetscInt_FMT ": boundary components %" PetscInt_FMT "; an interface node has all its DOFs on the boundary (123 for a node of solid elements only, 123456 otherwise)", d->node_id[n], mask[n]);
      PetscCall(PetscFree(mask));
      PetscCall(ierr);
    }
  }
  for (PetscInt n = 0; n < d->nnodes; n++) {
    if (!mask[n]) continue;
    if (r->spider[n] >= 0) {
      char g[64];
      PetscCall(SpiderName(d, r->spider[n], g, sizeof(g)));
      PetscCall(TextAdd(iface, "%s%s", iface->len ? "," : "", g));
    } else if (r->mesh[n] >= 0) plain = PETSC_TRUE;
    else nfree++;
  }
  if (plain) PetscCall(TextAdd(iface, "%saset", iface->len ? "," : ""));
  PetscCall(TextAdd(notes, "interface: the ASET/ASET1 nodes (when the run names no -interface)"));
  if (nfree) PetscCall(TextAdd(notes, "; %" PetscInt_FMT " ASET node(s) attached to no element (no DOF)", nfree));
  PetscCall(TextAdd(notes, "\n"));
  PetscCall(PetscFree(mask));
  PetscFunctionReturn(0);
}

/* The lists (-fix, -interface, -spider, -beams, -pointmass) first, then the per-group values. */
static PetscErrorCode ModelOptions(const CmsDeck *d, const DeckRoles *r, PetscInt spc_sid, Text *o, Text *notes)
{
  Text      beams = {0}, shells = {0}, spiders = {0}, pms = {0}, fix = {0}, iface = {0}, vals = {0};
  PetscReal wtmass = d->has_wtmass ? d->wtmass : 1.0;
  PetscBool *used, shear = PETSC_FALSE;
  PetscInt   ns4r = 0;
  PetscInt  *ncls, *cls;
  PetscErrorCode ierr = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(PetscMax(d->nprops, 1), &used));
  PetscCall(PetscMalloc2(PetscMax(d->nprops, 1), &ncls, PetscMax(d->nbeams, 1), &cls));
  for (PetscInt e = 0; e < d->nelems; e++) used[d->elem_prop[e]] = PETSC_TRUE;
  ierr = BeamClasses(d, cls, ncls);
  for (PetscInt p = 0; p < d->nprops && !ierr; p++) {
    char g[CMS_NAME_LEN];
    if (!used[p]) continue;
    if (d->props[p].type == CMS_DECK_PROP_BEAM)
      for (PetscInt k = 0; k < ncls[p] && !ierr; k++) ierr = BeamOptions(d, p, k, ncls[p], cls, wtmass, &vals, &beams);
    else if (d->props[p].type == CMS_DECK_PROP_SHELL) ierr = ShellOptions(d, p, wtmass, &vals, &shells, &shear);
    else {
      ierr = PropSetName(d, p, g, sizeof(g));
      if (!ierr) ierr = MaterialOptions(d, p, g, wtmass, &vals);
    }
  }
  PetscCall(PetscFree(used));
  PetscCall(PetscFree2(ncls, cls));
  for (PetscInt s = 0; s < d->nrbe2 + d->nrbe3 && !ierr; s++) ierr = SpiderOptions(d, r, s, &vals, &spiders);
  for (PetscInt q = 0; q < d->nmasses && !ierr; q++) ierr = MassOptions(d, r, q, wtmass, &vals, &pms);
  if (!ierr) ierr = SupportOptions(d, r, spc_sid, &fix, notes);
  if (!ierr) ierr = InterfaceOptions(d, r, &iface, notes);
  if (!ierr && fix.len) ierr = TextAdd(o, "-fix %s\n", fix.s);
  if (!ierr && iface.len) ierr = TextAdd(o, "-interface %s\n", iface.s);
  if (!ierr && spiders.len) ierr = TextAdd(o, "-spider %s\n", spiders.s);
  if (!ierr && beams.len) ierr = TextAdd(o, "-beams %s\n", beams.s);
  if (!ierr && shells.len) ierr = TextAdd(o, "-shells %s\n", shells.s);
  if (!ierr && pms.len) ierr = TextAdd(o, "-pointmass %s\n", pms.s);
  if (!ierr && vals.len) ierr = TextAdd(o, "%s", vals.s);
  PetscCall(PetscFree(vals.s));
  PetscCall(PetscFree(beams.s));
  PetscCall(PetscFree(shells.s));
  PetscCall(PetscFree(spiders.s));
  PetscCall(PetscFree(pms.s));
  PetscCall(PetscFree(fix.s));
  PetscCall(PetscFree(iface.s));
  PetscCall(ierr);
  /* what flexcms does differently from the deck's own solver */
  if (d->format == CMS_DECK_NASTRAN && d->coupmass != 1)
    PetscCall(TextAdd(notes, "mass: consistent element mass matrices; the deck has no PARAM,COUPMASS,1, so Nastran would use lumped mass (frequencies differ by the discretization error; compare with a run with PARAM,COUPMASS,1)\n"));
  else PetscCall(TextAdd(notes, "mass: consistent element mass matrices\n"));
  if (d->has_wtmass && d->wtmass != 1) PetscCall(TextAdd(notes, "mass: densities and point masses scaled by PARAM,WTMASS %g\n", (double)d->wtmass));
  for (PetscInt e = 0; e < d->nelems; e++) ns4r += d->elem_kind[e] == CMS_DECK_S4R;
  if (d->nsubstituted > ns4r) PetscCall(TextAdd(notes, "elements: %" PetscInt_FMT " reduced-integration or incompatible-mode element(s) read as full-integration elements\n", d->nsubstituted - ns4r));
  if (ns4r) {
    /* a different element, not only a different integration rule: said on stderr too */
    PetscCall(TextAdd(notes, "elements: %" PetscInt_FMT " S4R shell(s) read as flexcms' quad4 (DKQ bending, OPT membrane, full integration, no transverse shear flexibility)\n", ns4r));
    PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "flexcms: warning: %s: %" PetscInt_FMT " S4R element(s) (reduced integration, transverse shear flexible) are replaced by flexcms' quad4 shell (DKQ bending, OPT membrane, Kirchhoff); frequencies differ from Abaqus' by the element difference\n", d->files[0], ns4r));
  }
  if (shear) PetscCall(TextAdd(notes, "shells: %s; flexcms' shells are Kirchhoff shells without it (stiffer by a relative amount of order (t/L)^2)\n", d->format == CMS_DECK_NASTRAN ? "PSHELL MID3 gives Nastran's shells transverse shear flexibility" : "Abaqus' S3, S4 and S4R have transverse shear flexibility"));
  if (d->nskips) {
    PetscCall(TextAdd(notes, "skipped (no effect on K and M):"));
    for (PetscInt i = 0; i < d->nskips; i++) PetscCall(TextAdd(notes, "%s %s %" PetscInt_FMT, i ? "," : "", d->skips[i].name, d->skips[i].count));
    PetscCall(TextAdd(notes, "\n"));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckModelOptions(const CmsDeck *deck, PetscInt spc_sid, char **options, char **notes)
{
  DeckRoles      r;
  Text           o = {0}, n = {0};
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  *options = *notes = NULL;
  PetscCall(RolesCreate(deck, &r));
  ierr = TextAdd(&o, "");
  if (!ierr) ierr = TextAdd(&n, "");
  if (!ierr) ierr = ModelOptions(deck, &r, spc_sid, &o, &n);
  PetscCall(RolesDestroy(&r));
  if (ierr) {
    PetscCall(PetscFree(o.s));
    PetscCall(PetscFree(n.s));
  }
  PetscCall(ierr);
  *options = o.s;
  *notes   = n.s;
  PetscFunctionReturn(0);
}

/* ---- The registered formats (src/mesh/formats.c): a deck read with the format's reader, not
   by the extension (-mesh_format may name it) ---- */

static PetscErrorCode LoadDeck(const char path[], PetscBool nastran, CmsDeck *deck)
{
  PetscFunctionBeginUser;
  if (nastran) PetscCall(CmsDeckLoadNastran(path, deck));
  else PetscCall(CmsDeckLoadAbaqus(path, deck));
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadDeck(const char path[], PetscBool nastran, const CmsMeshReadOptions *opts, CmsMesh *mesh)
{
  CmsDeck        deck;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(LoadDeck(path, nastran, &deck));
  ierr = CmsDeckToMesh(&deck, opts, mesh);
  PetscCall(CmsDeckDestroy(&deck));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static PetscErrorCode DeckOptions(const char path[], PetscBool nastran, PetscInt spc_sid, char **options, char **notes)
{
  CmsDeck        deck;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(LoadDeck(path, nastran, &deck));
  ierr = CmsDeckModelOptions(&deck, spc_sid, options, notes);
  PetscCall(CmsDeckDestroy(&deck));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckReadNastran(const char path[], const CmsMeshReadOptions *opts, CmsMesh *mesh)
{
  PetscFunctionBeginUser;
  PetscCall(ReadDeck(path, PETSC_TRUE, opts, mesh));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckReadAbaqus(const char path[], const CmsMeshReadOptions *opts, CmsMesh *mesh)
{
  PetscFunctionBeginUser;
  PetscCall(ReadDeck(path, PETSC_FALSE, opts, mesh));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckOptionsNastran(const char path[], PetscInt spc_sid, char **options, char **notes)
{
  PetscFunctionBeginUser;
  PetscCall(DeckOptions(path, PETSC_TRUE, spc_sid, options, notes));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckOptionsAbaqus(const char path[], PetscInt spc_sid, char **options, char **notes)
{
  PetscFunctionBeginUser;
  PetscCall(DeckOptions(path, PETSC_FALSE, spc_sid, options, notes));
  PetscFunctionReturn(0);
}
