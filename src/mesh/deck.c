/* The neutral deck structure (include/cms_deck.h): growth while reading, the finishing passes
   shared by the Nastran and Abaqus readers (duplicate ids, cross-references, Gmsh node order,
   sets), lookups, destroy and the summary. */
#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include <petscviewer.h>

#include "deck_impl.h"

const char *const CmsDeckElemKindNames[] = {"CTETRA", "CPENTA", "CHEXA", "CTRIA3", "CQUAD4", "CBAR", "CBEAM", "C3D4", "C3D10", "C3D8", "C3D8R", "C3D8I", "C3D20", "C3D20R", "C3D6", "S3", "S4", "S4R", NULL};

PetscBool CmsDeckElemKindIsSubstitute(CmsDeckElemKind kind)
{
  return (PetscBool)(kind == CMS_DECK_C3D8R || kind == CMS_DECK_C3D8I || kind == CMS_DECK_C3D20R || kind == CMS_DECK_S4R);
}

/* ---------------------------------------------------------------------------------------
   Node orders. Gmsh-order node k is the deck's node perm[k].
   Nastran CTETRA G5..G10 and Abaqus C3D10 5..10 lie on the edges 1-2, 2-3, 3-1, 1-4, 2-4, 3-4;
   Gmsh's tet10 edge nodes are 0-1, 1-2, 2-0, 3-0, 3-2, 3-1 (0-based).
   Nastran CHEXA G9..G20: bottom edges 1-2, 2-3, 3-4, 4-1, vertical edges 1-5, 2-6, 3-7, 4-8, top
   edges 5-6, 6-7, 7-8, 8-5. Abaqus C3D20 9..20: bottom edges, top edges, vertical edges.
   Vertices and the linear types are in the same order in all three conventions. */
static const PetscInt perm_identity[20] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19};
static const PetscInt nas_tet10_edges[6][2] = {
  {0, 1},
  {1, 2},
  {2, 0},
  {0, 3},
  {1, 3},
  {2, 3}
};
static const PetscInt nas_hex20_edges[12][2] = {
  {0, 1},
  {1, 2},
  {2, 3},
  {3, 0},
  {0, 4},
  {1, 5},
  {2, 6},
  {3, 7},
  {4, 5},
  {5, 6},
  {6, 7},
  {7, 4}
};
static const PetscInt abq_hex20_edges[12][2] = {
  {0, 1},
  {1, 2},
  {2, 3},
  {3, 0},
  {4, 5},
  {5, 6},
  {6, 7},
  {7, 4},
  {0, 4},
  {1, 5},
  {2, 6},
  {3, 7}
};
/* Mirror images (vertex maps that invert the orientation): tet swaps vertices 1 and 2, the hex
   and the wedge swap their bottom and top faces. */
static const PetscInt mirror_tet[4]   = {0, 2, 1, 3};
static const PetscInt mirror_hex[8]   = {4, 5, 6, 7, 0, 1, 2, 3};
static const PetscInt mirror_wedge[6] = {3, 4, 5, 0, 1, 2};

static PetscInt perm_nas_tet10[10], perm_nas_hex20[20], perm_abq_hex20[20];
static PetscInt perm_mirror[CMS_ELEM_NTYPES][20];
static PetscBool perms_ready = PETSC_FALSE;

/* Position among the mid-edge nodes of edge {a, b} in an edge list, -1 if none. */
static PetscInt EdgeIndex(PetscInt n, const PetscInt (*edges)[2], PetscInt a, PetscInt b)
{
  for (PetscInt k = 0; k < n; k++)
    if ((edges[k][0] == a && edges[k][1] == b) || (edges[k][0] == b && edges[k][1] == a)) return k;
  return -1;
}

/* perm for a quadratic type: vertices identical, Gmsh edge node first+k from the source edge
   list position of the same vertex pair. */
static PetscErrorCode BuildEdgePerm(CmsElemType type, PetscInt nsrc, const PetscInt (*src_edges)[2], PetscInt perm[])
{
  PetscInt first, nmid;
  const PetscInt (*ends)[2];

  PetscFunctionBeginUser;
  PetscCall(CmsElemMidEdgeNodes(type, &first, &nmid, &ends));
  PetscCheck(nmid == nsrc, PETSC_COMM_SELF, PETSC_ERR_PLIB, "edge tables disagree");
  for (PetscInt a = 0; a < first; a++) perm[a] = a;
  for (PetscInt k = 0; k < nmid; k++) {
    PetscInt s = EdgeIndex(nsrc, src_edges, ends[k][0], ends[k][1]);
    PetscCheck(s >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "edge tables disagree");
    perm[first + k] = first + s;
  }
  PetscFunctionReturn(0);
}

/* Mirror permutation of a Gmsh-ordered element: vertex a -> vmap[a], edge nodes follow their
   edges' images. */
static PetscErrorCode BuildMirror(CmsElemType type, const PetscInt vmap[])
{
  PetscInt first, nmid, nv;
  const PetscInt (*ends)[2];

  PetscFunctionBeginUser;
  PetscCall(CmsElemMidEdgeNodes(type, &first, &nmid, &ends));
  nv = nmid ? first : CmsElemNumNodes(type);
  for (PetscInt a = 0; a < nv; a++) perm_mirror[type][a] = vmap[a];
  for (PetscInt k = 0; k < nmid; k++) {
    PetscInt s = EdgeIndex(nmid, ends, vmap[ends[k][0]], vmap[ends[k][1]]);
    PetscCheck(s >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "mirror of %s", CmsElemTypeNames[type]);
    perm_mirror[type][first + k] = first + s;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode DeckPermsSetUp(void)
{
  PetscFunctionBeginUser;
  if (perms_ready) PetscFunctionReturn(0);
  PetscCall(BuildEdgePerm(CMS_ELEM_TET10, 6, nas_tet10_edges, perm_nas_tet10));
  PetscCall(BuildEdgePerm(CMS_ELEM_HEX20, 12, nas_hex20_edges, perm_nas_hex20));
  PetscCall(BuildEdgePerm(CMS_ELEM_HEX20, 12, abq_hex20_edges, perm_abq_hex20));
  PetscCall(BuildMirror(CMS_ELEM_TET4, mirror_tet));
  PetscCall(BuildMirror(CMS_ELEM_TET10, mirror_tet));
  PetscCall(BuildMirror(CMS_ELEM_HEX8, mirror_hex));
  PetscCall(BuildMirror(CMS_ELEM_HEX20, mirror_hex));
  PetscCall(BuildMirror(CMS_ELEM_WEDGE6, mirror_wedge));
  perms_ready = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckElemPermutation(CmsDeckElemKind kind, CmsElemType type, PetscInt *n, const PetscInt **perm)
{
  PetscFunctionBeginUser;
  PetscCall(DeckPermsSetUp());
  *n    = CmsElemNumNodes(type);
  *perm = perm_identity;
  if (type == CMS_ELEM_TET10) *perm = perm_nas_tet10; /* CTETRA and C3D10 agree */
  else if (type == CMS_ELEM_HEX20) *perm = (kind == CMS_DECK_CHEXA) ? perm_nas_hex20 : perm_abq_hex20;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckElemSourceOrder(const CmsDeck *deck, PetscInt e, PetscInt nodes[])
{
  const PetscInt *perm, *en = deck->elem_nodes + deck->elem_ptr[e];
  PetscInt        n, tmp[CMS_ELEM_MAX_NODES];

  PetscFunctionBeginUser;
  PetscCheck(e >= 0 && e < deck->nelems, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "element index %" PetscInt_FMT " out of range", e);
  PetscCall(CmsDeckElemPermutation(deck->elem_kind[e], deck->elem_type[e], &n, &perm));
  n = deck->elem_ptr[e + 1] - deck->elem_ptr[e];
  for (PetscInt k = 0; k < n; k++) tmp[k] = en[k];
  if (deck->elem_flip[e]) /* undo the mirror: stored[k] = unflipped[mirror[k]] */
    for (PetscInt k = 0; k < n; k++) tmp[perm_mirror[deck->elem_type[e]][k]] = en[k];
  for (PetscInt k = 0; k < n; k++) nodes[perm[k]] = tmp[k];
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Messages, files, growth */

void DeckFormat(DeckBuilder *b, CmsDeckSource src, const char *fmt, ...)
{
  size_t  n = 0;
  va_list ap;

  if (src.file >= 0 && src.file < b->deck->nfiles) n = (size_t)snprintf(b->msg, sizeof(b->msg), "%s:%" PetscInt_FMT ": ", b->deck->files[src.file], src.line);
  if (n >= sizeof(b->msg)) return;
  va_start(ap, fmt);
  vsnprintf(b->msg + n, sizeof(b->msg) - n, fmt, ap);
  va_end(ap);
}

PetscErrorCode DeckFail(DeckBuilder *b)
{
  SETERRQ(PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s", b->msg);
}

PetscErrorCode DeckGrow(size_t elem_size, PetscInt64 need, PetscInt *cap, void **ptr)
{
  PetscInt64 ncap;

  PetscFunctionBeginUser;
  if (need <= *cap) PetscFunctionReturn(0);
  PetscCheck(need <= PETSC_MAX_INT / 2, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "deck too large for 32-bit PetscInt (%" PetscInt64_FMT " entries)", need);
  ncap = PetscMax(PetscMax(need, 2 * (PetscInt64)*cap), 16);
  PetscCall(PetscRealloc(elem_size * (size_t)ncap, ptr));
  *cap = (PetscInt)ncap;
  PetscFunctionReturn(0);
}

uint64_t DeckHash(uint64_t h, const void *data, size_t n)
{
  const unsigned char *p = (const unsigned char *)data;
  /* 8 bytes at a time (FNV-1a on words, with a shift to mix the high bits down), then bytes */
  for (; n >= 8; n -= 8, p += 8) {
    uint64_t w;
    memcpy(&w, p, 8);
    h ^= w;
    h *= 1099511628211ULL;
    h ^= h >> 32;
  }
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}

/* Decimal text to the nearest double without strtod where that is exact and cheap:
   mantissa m (at most 19 significant digits) times 10^e.
   - m <= 2^53 and |e| <= 22: m and 10^|e| are doubles, one IEEE multiplication or division
     rounds correctly (Clinger's fast path);
   - with x87 extended precision (64-bit significand), |e| <= 27: m and 10^|e| (5^27 < 2^64) are
     exact and the one operation is within half an extended ulp of the value; rounding that to
     double gives the double nearest the value unless it lies within one extended ulp of a
     midpoint between two doubles (the 11 extra bits near 10000000000b), which is left to strtod.
   Returns PETSC_FALSE when the text is not [+-]digits[.digits][(eEdD)[+-]digits] or the value
   is not covered (the caller uses strtod). */
PetscBool DeckFastReal(const char *s, PetscInt n, PetscReal *v)
{
  static const double p10[23] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  PetscInt        i = 0, nd = 0, frac = 0, e = 0;
  uint64_t        m = 0;
  PetscBool       neg = PETSC_FALSE, point = PETSC_FALSE, digit = PETSC_FALSE;

  if (i < n && (s[i] == '+' || s[i] == '-')) neg = (PetscBool)(s[i++] == '-');
  for (; i < n; i++) {
    const char c = s[i];
    if (c >= '0' && c <= '9') {
      digit = PETSC_TRUE;
      if (point) frac++;
      if (m || c != '0') {
        if (nd == 19) return PETSC_FALSE;
        m = 10 * m + (uint64_t)(c - '0');
        nd++;
      }
    } else if (c == '.' && !point) point = PETSC_TRUE;
    else break;
  }
  if (!digit) return PETSC_FALSE;
  if (i < n) {
    const char c = s[i++];
    PetscBool  eneg = PETSC_FALSE;
    if (c != 'e' && c != 'E' && c != 'd' && c != 'D') return PETSC_FALSE;
    if (i < n && (s[i] == '+' || s[i] == '-')) eneg = (PetscBool)(s[i++] == '-');
    if (i >= n) return PETSC_FALSE;
    for (; i < n; i++) {
      if (s[i] < '0' || s[i] > '9' || e > 10000) return PETSC_FALSE;
      e = 10 * e + (s[i] - '0');
    }
    if (eneg) e = -e;
  }
  e -= frac;
  if (!m) {
    *v = neg ? -0.0 : 0.0;
    return PETSC_TRUE;
  }
  if (m <= (1ULL << 53) && e >= -22 && e <= 22) {
    double d = (double)m;
    d        = e < 0 ? d / p10[-e] : d * p10[e];
    *v       = neg ? -d : d;
    return PETSC_TRUE;
  }
#if (defined(__x86_64__) || defined(__i386__)) && LDBL_MANT_DIG == 64
  if (e >= -27 && e <= 27) {
    /* 10^k = 2^k 5^k is exact in the 64-bit significand for k <= 27 (5^27 < 2^64) */
    static const long double p10l[28] = {1e0L, 1e1L, 1e2L, 1e3L, 1e4L, 1e5L, 1e6L, 1e7L, 1e8L, 1e9L, 1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L, 1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};
    long double r = (long double)m;
    uint64_t    bits;
    unsigned    low;
    r = e < 0 ? r / p10l[-e] : r * p10l[e];
    memcpy(&bits, &r, sizeof(bits)); /* the x87 format: the 64-bit significand first, leading bit explicit */
    low = (unsigned)(bits & 0x7FF);
    if (low >= 0x3FF && low <= 0x401) return PETSC_FALSE;
    if (r > (long double)DBL_MAX || r < (long double)DBL_MIN) return PETSC_FALSE;
    *v = neg ? -(double)r : (double)r;
    return PETSC_TRUE;
  }
#endif
  return PETSC_FALSE;
}

PetscErrorCode DeckAddFile(DeckBuilder *b, const char path[], PetscInt *index)
{
  CmsDeck *d = b->deck;

  PetscFunctionBeginUser;
  PetscCall(DeckGrow(sizeof(*d->files), d->nfiles + 1, &b->cap_files, (void **)&d->files));
  PetscCall(PetscStrncpy(d->files[d->nfiles], path, PETSC_MAX_PATH_LEN));
  *index = d->nfiles++;
  PetscFunctionReturn(0);
}

PetscErrorCode DeckIncludePath(const char parent[], const char name[], char out[], size_t len)
{
  const char *slash = strrchr(parent, '/');

  PetscFunctionBeginUser;
  if (name[0] == '/' || !slash) PetscCall(PetscStrncpy(out, name, len));
  else {
    int n = snprintf(out, len, "%.*s/%s", (int)(slash - parent), parent, name);
    PetscCheck(n >= 0 && (size_t)n < len, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "include path too long: %s", name);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode DeckReadFile(DeckBuilder *b, const char path[], CmsDeckSource from, char **buf, size_t *len)
{
  FILE          *fp;
  struct stat    st;
  size_t         nread;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  *buf = NULL;
  *len = 0;
  fp   = fopen(path, "rb");
  /* the deck itself: PETSC_ERR_FILE_OPEN; an included file: an input error of the includer */
  if (!fp) {
    DeckFormat(b, from, "cannot open %s: %s", path, strerror(errno));
    SETERRQ(PETSC_COMM_SELF, from.file < 0 ? PETSC_ERR_FILE_OPEN : PETSC_ERR_USER_INPUT, "%s", b->msg);
  }
  if (fstat(fileno(fp), &st) || !S_ISREG(st.st_mode)) {
    fclose(fp);
    DeckFormat(b, from, "%s is not a regular file", path);
    SETERRQ(PETSC_COMM_SELF, from.file < 0 ? PETSC_ERR_FILE_OPEN : PETSC_ERR_USER_INPUT, "%s", b->msg);
  }
  ierr = PetscMalloc1((size_t)st.st_size + 1, buf);
  if (ierr) {
    fclose(fp);
    PetscCall(ierr);
  }
  nread = st.st_size ? fread(*buf, 1, (size_t)st.st_size, fp) : 0;
  fclose(fp);
  if (nread != (size_t)st.st_size) {
    PetscCall(PetscFree(*buf));
    DeckFormat(b, from, "%s: read %zu of %zu bytes", path, nread, (size_t)st.st_size);
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s", b->msg);
  }
  (*buf)[nread] = 0;
  *len          = nread;
  PetscFunctionReturn(0);
}

PetscErrorCode DeckSkip(DeckBuilder *b, const char name[], CmsDeckSource src)
{
  CmsDeck *d = b->deck;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < d->nskips; i++)
    if (!strcmp(d->skips[i].name, name)) {
      d->skips[i].count++;
      PetscFunctionReturn(0);
    }
  PetscCall(DeckGrow(sizeof(*d->skips), d->nskips + 1, &b->cap_skips, (void **)&d->skips));
  PetscCall(PetscMemzero(&d->skips[d->nskips], sizeof(CmsDeckSkip)));
  PetscCall(PetscStrncpy(d->skips[d->nskips].name, name, sizeof(d->skips[0].name)));
  d->skips[d->nskips].count = 1;
  d->skips[d->nskips].first = src;
  d->nskips++;
  PetscFunctionReturn(0);
}

PetscBool DeckComponents(const char *s, size_t n, PetscBool allow_zero, PetscInt *mask)
{
  *mask = 0;
  if (!n) return PETSC_FALSE;
  if (allow_zero && n == 1 && s[0] == '0') return PETSC_TRUE;
  for (size_t i = 0; i < n; i++) {
    if (s[i] < '1' || s[i] > '6') return PETSC_FALSE;
    if (*mask & (1 << (s[i] - '1'))) return PETSC_FALSE; /* repeated digit */
    *mask |= 1 << (s[i] - '1');
  }
  return PETSC_TRUE;
}

/* ---------------------------------------------------------------------------------------
   Appending entities */

PetscErrorCode DeckAddNode(DeckBuilder *b, PetscInt id, const PetscReal x[3], PetscInt cp, PetscInt cd, PetscInt ps, CmsDeckSource src, uint64_t hash)
{
  CmsDeck *d = b->deck;
  PetscInt n = d->nnodes, cap = b->cap_nodes;

  PetscFunctionBeginUser;
  if (n + 1 > cap) {
    PetscInt c;
    c = cap;
    PetscCall(DeckGrow(sizeof(PetscInt), n + 1, &c, (void **)&d->node_id));
    c = cap;
    PetscCall(DeckGrow(3 * sizeof(PetscReal), n + 1, &c, (void **)&d->node_x));
    c = cap;
    PetscCall(DeckGrow(sizeof(PetscInt), n + 1, &c, (void **)&d->node_cp));
    c = cap;
    PetscCall(DeckGrow(sizeof(PetscInt), n + 1, &c, (void **)&d->node_cd));
    c = cap;
    PetscCall(DeckGrow(sizeof(PetscInt), n + 1, &c, (void **)&d->node_ps));
    c = cap;
    PetscCall(DeckGrow(sizeof(CmsDeckSource), n + 1, &c, (void **)&d->node_src));
    c = cap;
    PetscCall(DeckGrow(sizeof(uint64_t), n + 1, &c, (void **)&b->h_node));
    b->cap_nodes = c;
  }
  d->node_id[n] = id;
  for (PetscInt k = 0; k < 3; k++) d->node_x[3 * n + k] = x[k];
  d->node_cp[n]  = cp;
  d->node_cd[n]  = cd;
  d->node_ps[n]  = ps;
  d->node_src[n] = src;
  b->h_node[n]   = hash;
  d->nnodes++;
  PetscFunctionReturn(0);
}

PetscErrorCode DeckAddElem(DeckBuilder *b, PetscInt id, CmsDeckElemKind kind, CmsElemType type, PetscInt pid, PetscInt n, const PetscInt node_ids[], CmsDeckSource src, uint64_t hash, PetscInt *index)
{
  CmsDeck *d = b->deck;
  PetscInt e = d->nelems, cap = b->cap_elems, off;

  PetscFunctionBeginUser;
  if (e + 2 > cap) {
    PetscInt c;
    c = cap;
    PetscCall(DeckGrow(sizeof(PetscInt), e + 2, &c, (void **)&d->elem_id));
    c = cap;
    PetscCall(DeckGrow(sizeof(CmsElemType), e + 2, &c, (void **)&d->elem_type));
    c = cap;
    PetscCall(DeckGrow(sizeof(CmsDeckElemKind), e + 2, &c, (void **)&d->elem_kind));
    c = cap;
    PetscCall(DeckGrow(sizeof(PetscInt), e + 2, &c, (void **)&d->elem_ptr));
    c = cap;
    PetscCall(DeckGrow(sizeof(PetscInt), e + 2, &c, (void **)&d->elem_prop));
    c = cap;
    PetscCall(DeckGrow(sizeof(PetscBool), e + 2, &c, (void **)&d->elem_flip));
    c = cap;
    PetscCall(DeckGrow(sizeof(CmsDeckSource), e + 2, &c, (void **)&d->elem_src));
    c = cap;
    PetscCall(DeckGrow(sizeof(uint64_t), e + 2, &c, (void **)&b->h_elem));
    b->cap_elems = c;
  }
  if (!e) d->elem_ptr[0] = 0;
  off = d->elem_ptr[e];
  PetscCall(DeckGrow(sizeof(PetscInt), (PetscInt64)off + n, &b->cap_enodes, (void **)&d->elem_nodes));
  for (PetscInt k = 0; k < n; k++) d->elem_nodes[off + k] = node_ids[k];
  d->elem_id[e]      = id;
  d->elem_type[e]    = type;
  d->elem_kind[e]    = kind;
  d->elem_prop[e]    = pid;
  d->elem_flip[e]    = PETSC_FALSE;
  d->elem_src[e]     = src;
  d->elem_ptr[e + 1] = off + n;
  b->h_elem[e]       = hash;
  d->nelems++;
  if (CmsDeckElemKindIsSubstitute(kind)) d->nsubstituted++;
  if (index) *index = e;
  PetscFunctionReturn(0);
}

PetscErrorCode DeckAddBeam(DeckBuilder *b, PetscInt elem, const PetscReal v[3], PetscInt g0_id, const char offt[4])
{
  CmsDeck *d = b->deck;

  PetscFunctionBeginUser;
  PetscCall(DeckGrow(sizeof(*d->beams), d->nbeams + 1, &b->cap_beams, (void **)&d->beams));
  {
    PetscInt c = b->cap_beam_offt;
    PetscCall(DeckGrow(sizeof(*b->beam_offt), d->nbeams + 1, &c, (void **)&b->beam_offt));
    b->cap_beam_offt = c;
  }
  d->beams[d->nbeams].elem = elem;
  for (PetscInt k = 0; k < 3; k++) d->beams[d->nbeams].v[k] = v[k];
  d->beams[d->nbeams].g0 = g0_id;
  memcpy(b->beam_offt[d->nbeams], offt, 4);
  d->nbeams++;
  PetscFunctionReturn(0);
}

#define DECK_APPEND(arr, count, cap, harr, item, hash) \
  do { \
    PetscInt c_ = (cap); \
    PetscCall(DeckGrow(sizeof(*(arr)), (count) + 1, &c_, (void **)&(arr))); \
    c_ = (cap); \
    PetscCall(DeckGrow(sizeof(uint64_t), (count) + 1, &c_, (void **)&(harr))); \
    (cap)            = c_; \
    (arr)[(count)]   = *(item); \
    (harr)[(count)++] = (hash); \
  } while (0)

PetscErrorCode DeckAddProp(DeckBuilder *b, const CmsDeckProp *p, uint64_t hash)
{
  PetscFunctionBeginUser;
  DECK_APPEND(b->deck->props, b->deck->nprops, b->cap_props, b->h_prop, p, hash);
  PetscFunctionReturn(0);
}
PetscErrorCode DeckAddMat(DeckBuilder *b, const CmsDeckMat *m, uint64_t hash)
{
  PetscFunctionBeginUser;
  DECK_APPEND(b->deck->mats, b->deck->nmats, b->cap_mats, b->h_mat, m, hash);
  PetscFunctionReturn(0);
}
PetscErrorCode DeckAddCoord(DeckBuilder *b, const CmsDeckCoord *c, uint64_t hash)
{
  PetscFunctionBeginUser;
  DECK_APPEND(b->deck->coords, b->deck->ncoords, b->cap_coords, b->h_coord, c, hash);
  PetscFunctionReturn(0);
}
PetscErrorCode DeckAddMass(DeckBuilder *b, const CmsDeckMass *m, uint64_t hash)
{
  PetscFunctionBeginUser;
  DECK_APPEND(b->deck->masses, b->deck->nmasses, b->cap_masses, b->h_mass, m, hash);
  PetscFunctionReturn(0);
}
PetscErrorCode DeckAddRbe2(DeckBuilder *b, const CmsDeckRbe2 *r, uint64_t hash)
{
  PetscFunctionBeginUser;
  DECK_APPEND(b->deck->rbe2, b->deck->nrbe2, b->cap_rbe2, b->h_rbe2, r, hash);
  PetscFunctionReturn(0);
}
PetscErrorCode DeckAddRbe3(DeckBuilder *b, const CmsDeckRbe3 *r, uint64_t hash)
{
  PetscFunctionBeginUser;
  DECK_APPEND(b->deck->rbe3, b->deck->nrbe3, b->cap_rbe3, b->h_rbe3, r, hash);
  PetscFunctionReturn(0);
}

PetscErrorCode DeckAddSpc(DeckBuilder *b, PetscInt sid, PetscInt step, PetscInt node_id, PetscInt mask, CmsDeckSource src)
{
  CmsDeck *d = b->deck;

  PetscFunctionBeginUser;
  PetscCall(DeckGrow(sizeof(*d->spcs), d->nspcs + 1, &b->cap_spcs, (void **)&d->spcs));
  d->spcs[d->nspcs].sid  = sid;
  d->spcs[d->nspcs].step = step;
  d->spcs[d->nspcs].node = node_id;
  d->spcs[d->nspcs].mask = mask;
  d->spcs[d->nspcs].src  = src;
  d->nspcs++;
  PetscFunctionReturn(0);
}

PetscErrorCode DeckAddAset(DeckBuilder *b, PetscInt node_id, PetscInt mask, CmsDeckSource src)
{
  CmsDeck *d = b->deck;

  PetscFunctionBeginUser;
  PetscCall(DeckGrow(sizeof(*d->asets), d->nasets + 1, &b->cap_asets, (void **)&d->asets));
  d->asets[d->nasets].sid  = 0;
  d->asets[d->nasets].step = 0;
  d->asets[d->nasets].node = node_id;
  d->asets[d->nasets].mask = mask;
  d->asets[d->nasets].src  = src;
  d->nasets++;
  PetscFunctionReturn(0);
}

PetscErrorCode DeckGetBSet(DeckBuilder *b, const char name[], CmsDeckSource src, PetscBool create, PetscInt *index)
{
  PetscFunctionBeginUser;
  *index = -1;
  for (PetscInt i = 0; i < b->nbsets; i++)
    if (!strcasecmp(b->bsets[i].name, name)) {
      *index = i;
      PetscFunctionReturn(0);
    }
  if (!create) PetscFunctionReturn(0);
  DeckCheck(b, strlen(name) < CMS_NAME_LEN, src, "set name too long (%zu characters, at most %d)", strlen(name), CMS_NAME_LEN - 1);
  PetscCall(DeckGrow(sizeof(*b->bsets), b->nbsets + 1, &b->cap_bsets, (void **)&b->bsets));
  PetscCall(PetscMemzero(&b->bsets[b->nbsets], sizeof(DeckBSet)));
  PetscCall(PetscStrncpy(b->bsets[b->nbsets].name, name, CMS_NAME_LEN));
  b->bsets[b->nbsets].src = src;
  *index                  = b->nbsets++;
  PetscFunctionReturn(0);
}

PetscErrorCode DeckBSetAdd(DeckBuilder *b, PetscInt set, PetscBool elems, PetscInt id)
{
  DeckBSet *s = &b->bsets[set];

  PetscFunctionBeginUser;
  if (elems) {
    PetscCall(DeckGrow(sizeof(PetscInt), s->ne + 1, &s->cap_e, (void **)&s->eid));
    s->eid[s->ne++] = id;
  } else {
    PetscCall(DeckGrow(sizeof(PetscInt), s->nn + 1, &s->cap_n, (void **)&s->nid));
    s->nid[s->nn++] = id;
  }
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Finishing: duplicates and lookups */

/* Sort an id list, giving the permutation perm (ids[perm[i]] ascending, ties by index). */
static PetscErrorCode SortedPerm(PetscInt n, const PetscInt ids[], PetscInt **perm)
{
  PetscInt *key;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(n, perm));
  for (PetscInt i = 0; i < n; i++) (*perm)[i] = i;
  {
    PetscInt i = 1;
    while (i < n && ids[i] > ids[i - 1]) i++;
    if (i >= n) PetscFunctionReturn(0); /* strictly ascending already (the usual deck) */
  }
  PetscCall(PetscMalloc1(n, &key));
  for (PetscInt i = 0; i < n; i++) key[i] = ids[i];
  /* PetscSortIntWithArray is not stable: sort (id, index) via a second pass on equal runs */
  PetscCall(PetscSortIntWithArray(n, key, *perm));
  for (PetscInt i = 0; i < n;) {
    PetscInt j = i + 1;
    while (j < n && key[j] == key[i]) j++;
    if (j - i > 1) PetscCall(PetscSortInt(j - i, *perm + i));
    i = j;
  }
  PetscCall(PetscFree(key));
  PetscFunctionReturn(0);
}

/* Binary search in a sorted permutation, after one guess: with ids numbered without gaps from
   the smallest (the usual deck) the id's rank is id - smallest. */
static PetscInt Lookup(PetscInt n, const PetscInt ids[], const PetscInt perm[], PetscInt id)
{
  PetscInt lo = 0, hi = n - 1;
  if (n > 0) {
    PetscInt64 g = (PetscInt64)id - ids[perm[0]];
    if (g >= 0 && g < n && ids[perm[g]] == id) return perm[g];
  }
  while (lo <= hi) {
    PetscInt mid = lo + (hi - lo) / 2, v = ids[perm[mid]];
    if (v == id) return perm[mid];
    if (v < id) lo = mid + 1;
    else hi = mid - 1;
  }
  return -1;
}

/* keep[i] = 0 for identical later duplicates; conflicting ones are errors. */
static PetscErrorCode FindDuplicates(DeckBuilder *b, const char what[], PetscInt n, const PetscInt ids[], const uint64_t hash[], const CmsDeckSource src[], size_t src_stride, PetscInt *perm, PetscBool keep[], PetscInt *nkept)
{
  PetscFunctionBeginUser;
  *nkept = n;
  for (PetscInt i = 0; i < n; i++) keep[i] = PETSC_TRUE;
  for (PetscInt i = 1; i < n; i++) {
    PetscInt a = perm[i - 1], c = perm[i];
    if (ids[a] != ids[c]) continue;
    {
      const CmsDeckSource *sa = (const CmsDeckSource *)((const char *)src + (size_t)a * src_stride);
      const CmsDeckSource *sc = (const CmsDeckSource *)((const char *)src + (size_t)c * src_stride);
      char                 where[PETSC_MAX_PATH_LEN + 32];
      snprintf(where, sizeof(where), "%s:%" PetscInt_FMT, sa->file >= 0 ? b->deck->files[sa->file] : "?", sa->line);
      DeckCheck(b, hash[a] == hash[c], *sc, "%s %" PetscInt_FMT " defined again, differently (first at %s)", what, ids[c], where);
    }
    /* identical: the later one goes; perm[i] takes the earlier one so runs chain */
    keep[c] = PETSC_FALSE;
    perm[i] = a;
    (*nkept)--;
  }
  PetscFunctionReturn(0);
}

/* Remove the entries with keep[i] false from a struct array. */
static void Compact(void *arr, size_t size, PetscInt n, const PetscBool keep[])
{
  PetscInt j = 0;
  for (PetscInt i = 0; i < n; i++) {
    if (!keep[i]) continue;
    if (i != j) memmove((char *)arr + (size_t)j * size, (char *)arr + (size_t)i * size, size);
    j++;
  }
}

static PetscErrorCode DedupeStruct(DeckBuilder *b, const char what[], void *arr, size_t size, size_t id_off, size_t src_off, PetscInt *n, const uint64_t hash[], PetscInt **perm_out)
{
  PetscInt  *ids, *perm, nkept;
  PetscBool *keep;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(*n, &ids));
  PetscCall(PetscMalloc1(*n, &keep));
  for (PetscInt i = 0; i < *n; i++) ids[i] = *(const PetscInt *)((const char *)arr + (size_t)i * size + id_off);
  PetscCall(SortedPerm(*n, ids, &perm));
  {
    PetscErrorCode ierr = FindDuplicates(b, what, *n, ids, hash, (const CmsDeckSource *)((const char *)arr + src_off), size, perm, keep, &nkept);
    if (ierr) {
      PetscCall(PetscFree(ids));
      PetscCall(PetscFree(keep));
      PetscCall(PetscFree(perm));
      PetscCall(ierr);
    }
  }
  if (nkept < *n) {
    /* identical duplicates of structs own no arrays except RBE lists, freed by the caller's
       hash equality guarantee: RBE duplicates free their lists here */
    b->deck->nduplicates += *n - nkept;
    Compact(arr, size, *n, keep);
    *n = nkept;
    for (PetscInt i = 0; i < *n; i++) ids[i] = *(const PetscInt *)((const char *)arr + (size_t)i * size + id_off);
    PetscCall(PetscFree(perm));
    PetscCall(SortedPerm(*n, ids, &perm));
  }
  PetscCall(PetscFree(ids));
  PetscCall(PetscFree(keep));
  if (perm_out) *perm_out = perm;
  else PetscCall(PetscFree(perm));
  PetscFunctionReturn(0);
}

/* RBE lists of identical duplicates are freed before the structs are compacted. */
static PetscErrorCode FreeDuplicateRbeLists(DeckBuilder *b)
{
  CmsDeck *d = b->deck;
  PetscInt *ids, *perm;

  PetscFunctionBeginUser;
  for (PetscInt pass = 0; pass < 2; pass++) {
    PetscInt n = pass ? d->nrbe3 : d->nrbe2;
    PetscCall(PetscMalloc1(n, &ids));
    for (PetscInt i = 0; i < n; i++) ids[i] = pass ? d->rbe3[i].id : d->rbe2[i].id;
    PetscCall(SortedPerm(n, ids, &perm));
    for (PetscInt i = 1; i < n; i++) {
      PetscInt a = perm[i - 1], c = perm[i];
      uint64_t ha = pass ? b->h_rbe3[a] : b->h_rbe2[a], hc = pass ? b->h_rbe3[c] : b->h_rbe2[c];
      if (ids[a] != ids[c] || ha != hc) continue;
      if (pass) {
        PetscCall(PetscFree(d->rbe3[c].nodes));
        PetscCall(PetscFree(d->rbe3[c].w));
        PetscCall(PetscFree(d->rbe3[c].comp));
        d->rbe3[c].n = 0;
      } else {
        PetscCall(PetscFree(d->rbe2[c].dep));
        d->rbe2[c].ndep = 0;
      }
    }
    PetscCall(PetscFree(perm));
    PetscCall(PetscFree(ids));
  }
  PetscFunctionReturn(0);
}

/* Nodes and elements are parallel arrays: compact each. */
static PetscErrorCode DedupeNodes(DeckBuilder *b)
{
  CmsDeck   *d = b->deck;
  PetscInt   n = d->nnodes, nkept;
  PetscBool *keep;

  PetscFunctionBeginUser;
  PetscCall(PetscFree(d->node_by_id));
  PetscCall(SortedPerm(n, d->node_id, &d->node_by_id));
  PetscCall(PetscMalloc1(n, &keep));
  {
    PetscErrorCode ierr = FindDuplicates(b, "GRID/node", n, d->node_id, b->h_node, d->node_src, sizeof(CmsDeckSource), d->node_by_id, keep, &nkept);
    if (ierr) {
      PetscCall(PetscFree(keep));
      PetscCall(ierr);
    }
  }
  if (nkept < n) {
    d->nduplicates += n - nkept;
    Compact(d->node_id, sizeof(PetscInt), n, keep);
    Compact(d->node_x, 3 * sizeof(PetscReal), n, keep);
    Compact(d->node_cp, sizeof(PetscInt), n, keep);
    Compact(d->node_cd, sizeof(PetscInt), n, keep);
    Compact(d->node_ps, sizeof(PetscInt), n, keep);
    Compact(d->node_src, sizeof(CmsDeckSource), n, keep);
    d->nnodes = nkept;
    PetscCall(PetscFree(d->node_by_id));
    PetscCall(SortedPerm(d->nnodes, d->node_id, &d->node_by_id));
  }
  PetscCall(PetscFree(keep));
  PetscFunctionReturn(0);
}

static PetscErrorCode DedupeElems(DeckBuilder *b)
{
  CmsDeck   *d = b->deck;
  PetscInt   n = d->nelems, nkept;
  PetscBool *keep;

  PetscFunctionBeginUser;
  PetscCall(PetscFree(d->elem_by_id));
  PetscCall(SortedPerm(n, d->elem_id, &d->elem_by_id));
  PetscCall(PetscMalloc1(n, &keep));
  {
    PetscErrorCode ierr = FindDuplicates(b, "element", n, d->elem_id, b->h_elem, d->elem_src, sizeof(CmsDeckSource), d->elem_by_id, keep, &nkept);
    if (ierr) {
      PetscCall(PetscFree(keep));
      PetscCall(ierr);
    }
  }
  if (nkept < n) {
    PetscInt j = 0, off = 0, *newidx;
    d->nduplicates += n - nkept;
    PetscCall(PetscMalloc1(n, &newidx));
    for (PetscInt e = 0; e < n; e++) {
      PetscInt s = d->elem_ptr[e], len = d->elem_ptr[e + 1] - s;
      newidx[e] = -1;
      if (!keep[e]) continue;
      memmove(d->elem_nodes + off, d->elem_nodes + s, (size_t)len * sizeof(PetscInt));
      d->elem_id[j]   = d->elem_id[e];
      d->elem_type[j] = d->elem_type[e];
      d->elem_kind[j] = d->elem_kind[e];
      d->elem_prop[j] = d->elem_prop[e];
      d->elem_flip[j] = d->elem_flip[e];
      d->elem_src[j]  = d->elem_src[e];
      d->elem_ptr[j]  = off;
      off += len;
      newidx[e] = j++;
    }
    d->elem_ptr[j] = off;
    for (PetscInt e = 0; e < n; e++)
      if (!keep[e] && CmsDeckElemKindIsSubstitute(d->elem_kind[e])) d->nsubstituted--;
    d->nelems = j;
    /* beams refer to elements by index; drop those of removed duplicates */
    {
      PetscInt k = 0;
      for (PetscInt i = 0; i < d->nbeams; i++) {
        if (newidx[d->beams[i].elem] < 0) continue;
        d->beams[k] = d->beams[i];
        memcpy(b->beam_offt[k], b->beam_offt[i], 4);
        d->beams[k++].elem = newidx[d->beams[i].elem];
      }
      d->nbeams = k;
    }
    PetscCall(PetscFree(newidx));
    PetscCall(PetscFree(d->elem_by_id));
    PetscCall(SortedPerm(d->nelems, d->elem_id, &d->elem_by_id));
  }
  PetscCall(PetscFree(keep));
  PetscFunctionReturn(0);
}

/* Nastran: element ids are unique across elements, CONM2, RBE2 and RBE3. */
static PetscErrorCode CheckElementIdSpace(DeckBuilder *b)
{
  CmsDeck       *d = b->deck;
  PetscInt       n = d->nelems + d->nmasses + d->nrbe2 + d->nrbe3, *ids, *perm, k = 0;
  CmsDeckSource *src;
  const char   **card;
  PetscErrorCode ierr = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(n, &ids));
  PetscCall(PetscMalloc1(n, &src));
  PetscCall(PetscMalloc1(n, &card));
  for (PetscInt i = 0; i < d->nelems; i++, k++) ids[k] = d->elem_id[i], src[k] = d->elem_src[i], card[k] = CmsDeckElemKindNames[d->elem_kind[i]];
  for (PetscInt i = 0; i < d->nmasses; i++, k++) ids[k] = d->masses[i].id, src[k] = d->masses[i].src, card[k] = "CONM2";
  for (PetscInt i = 0; i < d->nrbe2; i++, k++) ids[k] = d->rbe2[i].id, src[k] = d->rbe2[i].src, card[k] = "RBE2";
  for (PetscInt i = 0; i < d->nrbe3; i++, k++) ids[k] = d->rbe3[i].id, src[k] = d->rbe3[i].src, card[k] = "RBE3";
  ierr = SortedPerm(n, ids, &perm);
  for (PetscInt i = 1; !ierr && i < n; i++) {
    PetscInt a = perm[i - 1], c = perm[i];
    if (ids[a] != ids[c]) continue;
    DeckFormat(b, src[c], "%s %" PetscInt_FMT ": element id already used by %s at %s:%" PetscInt_FMT " (element ids are unique across elements, CONM2, RBE2 and RBE3)", card[c], ids[c], card[a], d->files[src[a].file], src[a].line);
    ierr = PETSC_ERR_USER_INPUT;
  }
  PetscCall(PetscFree(perm));
  PetscCall(PetscFree(ids));
  PetscCall(PetscFree(src));
  PetscCall(PetscFree(card));
  PetscCheck(!ierr, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s", b->msg);
  PetscFunctionReturn(0);
}

PetscErrorCode DeckBuilderBegin(CmsDeck *deck, CmsDeckFormat format, DeckBuilder *b)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(deck, sizeof(*deck)));
  PetscCall(PetscMemzero(b, sizeof(*b)));
  deck->format   = format;
  deck->coupmass = -1;
  deck->wtmass   = 1.0;
  deck->case_spc = -1;
  b->deck        = deck;
  PetscFunctionReturn(0);
}

PetscErrorCode DeckFinishIds(DeckBuilder *b)
{
  CmsDeck *d = b->deck;

  PetscFunctionBeginUser;
  PetscCall(DedupeNodes(b));
  PetscCall(DedupeElems(b));
  PetscCall(PetscFree(b->prop_by_id));
  PetscCall(PetscFree(b->mat_by_id));
  PetscCall(PetscFree(b->coord_by_id));
  PetscCall(DedupeStruct(b, "property", d->props, sizeof(CmsDeckProp), offsetof(CmsDeckProp, id), offsetof(CmsDeckProp, src), &d->nprops, b->h_prop, &b->prop_by_id));
  PetscCall(DedupeStruct(b, "material", d->mats, sizeof(CmsDeckMat), offsetof(CmsDeckMat, id), offsetof(CmsDeckMat, src), &d->nmats, b->h_mat, &b->mat_by_id));
  PetscCall(DedupeStruct(b, "coordinate system", d->coords, sizeof(CmsDeckCoord), offsetof(CmsDeckCoord, id), offsetof(CmsDeckCoord, src), &d->ncoords, b->h_coord, &b->coord_by_id));
  PetscCall(DedupeStruct(b, "CONM2", d->masses, sizeof(CmsDeckMass), offsetof(CmsDeckMass, id), offsetof(CmsDeckMass, src), &d->nmasses, b->h_mass, NULL));
  PetscCall(FreeDuplicateRbeLists(b));
  PetscCall(DedupeStruct(b, "RBE2", d->rbe2, sizeof(CmsDeckRbe2), offsetof(CmsDeckRbe2, id), offsetof(CmsDeckRbe2, src), &d->nrbe2, b->h_rbe2, NULL));
  PetscCall(DedupeStruct(b, "RBE3", d->rbe3, sizeof(CmsDeckRbe3), offsetof(CmsDeckRbe3, id), offsetof(CmsDeckRbe3, src), &d->nrbe3, b->h_rbe3, NULL));
  PetscCall(CheckElementIdSpace(b));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckFindNode(const CmsDeck *deck, PetscInt id, PetscInt *index)
{
  PetscFunctionBeginUser;
  *index = deck->node_by_id ? Lookup(deck->nnodes, deck->node_id, deck->node_by_id, id) : -1;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckFindElem(const CmsDeck *deck, PetscInt id, PetscInt *index)
{
  PetscFunctionBeginUser;
  *index = deck->elem_by_id ? Lookup(deck->nelems, deck->elem_id, deck->elem_by_id, id) : -1;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckFindProp(const CmsDeck *deck, PetscInt id, PetscInt *index)
{
  PetscFunctionBeginUser;
  *index = -1;
  for (PetscInt i = 0; i < deck->nprops; i++)
    if (deck->props[i].id == id) *index = i;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckFindMat(const CmsDeck *deck, PetscInt id, PetscInt *index)
{
  PetscFunctionBeginUser;
  *index = -1;
  for (PetscInt i = 0; i < deck->nmats; i++)
    if (deck->mats[i].id == id) *index = i;
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckFindSet(const CmsDeck *deck, const char name[], PetscInt *index)
{
  PetscInt lo = 0, hi = deck->nsets - 1;

  PetscFunctionBeginUser;
  *index = -1;
  while (lo <= hi) {
    PetscInt mid = lo + (hi - lo) / 2;
    int      c   = strcasecmp(deck->sets[mid].name, name);
    if (!c) {
      *index = mid;
      break;
    }
    if (c < 0) lo = mid + 1;
    else hi = mid - 1;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckSourceString(const CmsDeck *deck, CmsDeckSource src, char buf[], size_t len)
{
  const char *f = "?", *slash;

  PetscFunctionBeginUser;
  if (src.file >= 0 && src.file < deck->nfiles) {
    f     = deck->files[src.file];
    slash = strrchr(f, '/');
    if (slash) f = slash + 1;
  }
  snprintf(buf, len, "%s:%" PetscInt_FMT, f, src.line);
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Finishing: references */

static PetscErrorCode NodeIndex(DeckBuilder *b, PetscInt id, CmsDeckSource src, const char who[], PetscInt whoid, const char role[], PetscInt *index)
{
  PetscFunctionBeginUser;
  PetscCall(CmsDeckFindNode(b->deck, id, index));
  DeckCheck(b, *index >= 0, src, "%s %" PetscInt_FMT ": %s %" PetscInt_FMT " is not defined", who, whoid, role, id);
  PetscFunctionReturn(0);
}

/* Sign of det J at the centre of the linear element spanned by the vertices (Gmsh order). */
static PetscErrorCode VertexOrientation(CmsElemType type, const PetscReal x[], PetscReal *det)
{
  static const PetscReal c_tet[3] = {0.25, 0.25, 0.25}, c_hex[3] = {0, 0, 0}, c_wedge[3] = {1.0 / 3, 1.0 / 3, 0};
  CmsElemType            lin;
  const PetscReal       *c;
  PetscReal              N[8], dN[24], J[3][3] = {{0}};
  PetscInt               nv;

  PetscFunctionBeginUser;
  switch (type) {
  case CMS_ELEM_TET4:
  case CMS_ELEM_TET10: lin = CMS_ELEM_TET4, c = c_tet, nv = 4; break;
  case CMS_ELEM_HEX8:
  case CMS_ELEM_HEX20: lin = CMS_ELEM_HEX8, c = c_hex, nv = 8; break;
  case CMS_ELEM_WEDGE6: lin = CMS_ELEM_WEDGE6, c = c_wedge, nv = 6; break;
  default: *det = 1; PetscFunctionReturn(0);
  }
  PetscCall(CmsElemShapeFunctions(lin, c, N, dN));
  for (PetscInt a = 0; a < nv; a++)
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt j = 0; j < 3; j++) J[i][j] += x[3 * a + i] * dN[3 * a + j];
  *det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) + J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
  PetscFunctionReturn(0);
}

static PetscErrorCode FinishElements(DeckBuilder *b)
{
  CmsDeck *d = b->deck;

  PetscFunctionBeginUser;
  PetscCall(DeckPermsSetUp());
  for (PetscInt e = 0; e < d->nelems; e++) {
    PetscInt       *en = d->elem_nodes + d->elem_ptr[e], n = d->elem_ptr[e + 1] - d->elem_ptr[e], nperm, tmp[CMS_ELEM_MAX_NODES];
    const PetscInt *perm;
    const char     *card = CmsDeckElemKindNames[d->elem_kind[e]];
    PetscReal       x[3 * CMS_ELEM_MAX_NODES], det = 1;

    for (PetscInt k = 0; k < n; k++) PetscCall(NodeIndex(b, en[k], d->elem_src[e], card, d->elem_id[e], "node", &en[k]));
    for (PetscInt k = 0; k < n; k++)
      for (PetscInt l = 0; l < k; l++) DeckCheck(b, en[k] != en[l], d->elem_src[e], "%s %" PetscInt_FMT ": node %" PetscInt_FMT " appears twice", card, d->elem_id[e], d->node_id[en[k]]);
    PetscCall(CmsDeckElemPermutation(d->elem_kind[e], d->elem_type[e], &nperm, &perm));
    PetscCheck(nperm == n, PETSC_COMM_SELF, PETSC_ERR_PLIB, "element node count");
    for (PetscInt k = 0; k < n; k++) tmp[k] = en[perm[k]];
    for (PetscInt k = 0; k < n; k++) {
      en[k] = tmp[k];
      for (PetscInt i = 0; i < 3; i++) x[3 * k + i] = d->node_x[3 * tmp[k] + i];
    }
    PetscCall(VertexOrientation(d->elem_type[e], x, &det));
    if (det < 0) {
      /* Nastran numbers solid faces in either direction: mirror to a positive volume */
      for (PetscInt k = 0; k < n; k++) en[k] = tmp[perm_mirror[d->elem_type[e]][k]];
      d->elem_flip[e] = PETSC_TRUE;
      d->nflipped++;
    }
  }
  PetscFunctionReturn(0);
}

static PetscInt PropLookup(const DeckBuilder *b, PetscInt id)
{
  const CmsDeck *d = b->deck;
  PetscInt       lo = 0, hi = d->nprops - 1;
  while (lo <= hi) {
    PetscInt mid = lo + (hi - lo) / 2, v = d->props[b->prop_by_id[mid]].id;
    if (v == id) return b->prop_by_id[mid];
    if (v < id) lo = mid + 1;
    else hi = mid - 1;
  }
  return -1;
}

static PetscInt MatLookup(const DeckBuilder *b, PetscInt id)
{
  const CmsDeck *d = b->deck;
  PetscInt       lo = 0, hi = d->nmats - 1;
  while (lo <= hi) {
    PetscInt mid = lo + (hi - lo) / 2, v = d->mats[b->mat_by_id[mid]].id;
    if (v == id) return b->mat_by_id[mid];
    if (v < id) lo = mid + 1;
    else hi = mid - 1;
  }
  return -1;
}

static PetscErrorCode FinishProps(DeckBuilder *b)
{
  CmsDeck *d = b->deck;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < d->nprops; i++) {
    CmsDeckProp *p      = &d->props[i];
    PetscInt    *mid[3] = {&p->mid, &p->mid2, &p->mid3}, *mat[3] = {&p->mat, &p->mat2, &p->mat3};
    const char  *role[3] = {"material", "MID2 (bending) material", "MID3 (transverse shear) material"};

    for (PetscInt k = 0; k < 3; k++) {
      *mat[k] = -1;
      if (*mid[k] < 0 || (k > 0 && p->type != CMS_DECK_PROP_SHELL)) continue;
      *mat[k] = MatLookup(b, *mid[k]);
      DeckCheck(b, *mat[k] >= 0, p->src, "%s %" PetscInt_FMT ": references %s %" PetscInt_FMT ", which is not defined", p->card, p->id, role[k], *mid[k]);
    }
  }
  for (PetscInt e = 0; e < d->nelems; e++) {
    const char *card = CmsDeckElemKindNames[d->elem_kind[e]];
    PetscInt    pid  = d->elem_prop[e], p;
    CmsElemType t    = d->elem_type[e];
    CmsDeckPropType want;

    if (d->format == CMS_DECK_ABAQUS) DeckCheck(b, pid >= 0, d->elem_src[e], "%s element %" PetscInt_FMT ": no *SOLID SECTION or *SHELL SECTION covers it", card, d->elem_id[e]);
    p = PropLookup(b, pid);
    DeckCheck(b, p >= 0, d->elem_src[e], "%s %" PetscInt_FMT ": references property %" PetscInt_FMT ", which is not defined", card, d->elem_id[e], pid);
    want = (t == CMS_ELEM_TRI3 || t == CMS_ELEM_QUAD4) ? CMS_DECK_PROP_SHELL : (t == CMS_ELEM_BEAM2 ? CMS_DECK_PROP_BEAM : CMS_DECK_PROP_SOLID);
    DeckCheck(b, d->props[p].type == want, d->elem_src[e], "%s %" PetscInt_FMT ": property %" PetscInt_FMT " is a %s (%s:%" PetscInt_FMT "), not a %s property", card, d->elem_id[e], pid, d->props[p].card, d->files[d->props[p].src.file], d->props[p].src.line,
              want == CMS_DECK_PROP_SHELL ? "shell" : (want == CMS_DECK_PROP_BEAM ? "beam" : "solid"));
    d->elem_prop[e] = p;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode DeckFinishRefs(DeckBuilder *b)
{
  CmsDeck *d = b->deck;

  PetscFunctionBeginUser;
  PetscCall(FinishElements(b));
  PetscCall(FinishProps(b));
  for (PetscInt i = 0; i < d->nbeams; i++) {
    PetscInt e = d->beams[i].elem;
    if (d->beams[i].g0 > 0) PetscCall(NodeIndex(b, d->beams[i].g0, d->elem_src[e], CmsDeckElemKindNames[d->elem_kind[e]], d->elem_id[e], "orientation node G0", &d->beams[i].g0));
    else d->beams[i].g0 = -1;
  }
  for (PetscInt i = 0; i < d->nmasses; i++) PetscCall(NodeIndex(b, d->masses[i].node, d->masses[i].src, "CONM2", d->masses[i].id, "node", &d->masses[i].node));
  for (PetscInt i = 0; i < d->nrbe2; i++) {
    CmsDeckRbe2 *r = &d->rbe2[i];
    PetscInt     k = 0;
    PetscCall(NodeIndex(b, r->gn, r->src, "RBE2", r->id, "independent node GN", &r->gn));
    for (PetscInt j = 0; j < r->ndep; j++) {
      PetscBool dup = PETSC_FALSE;
      PetscInt  idx;
      PetscCall(NodeIndex(b, r->dep[j], r->src, "RBE2", r->id, "dependent node", &idx));
      DeckCheck(b, idx != r->gn, r->src, "RBE2 %" PetscInt_FMT ": node %" PetscInt_FMT " is both the independent node and a dependent node", r->id, r->dep[j]);
      for (PetscInt l = 0; l < k && !dup; l++) dup = (PetscBool)(r->dep[l] == idx);
      if (!dup) r->dep[k++] = idx;
    }
    r->ndep = k;
  }
  for (PetscInt i = 0; i < d->nrbe3; i++) {
    CmsDeckRbe3 *r = &d->rbe3[i];
    PetscCall(NodeIndex(b, r->ref, r->src, "RBE3", r->id, "reference node REFGRID", &r->ref));
    for (PetscInt j = 0; j < r->n; j++) PetscCall(NodeIndex(b, r->nodes[j], r->src, "RBE3", r->id, "node", &r->nodes[j]));
  }
  for (PetscInt i = 0; i < d->nspcs; i++) {
    const char *card = d->format == CMS_DECK_ABAQUS ? "*BOUNDARY" : "SPC";
    PetscCall(NodeIndex(b, d->spcs[i].node, d->spcs[i].src, card, d->spcs[i].sid, "node", &d->spcs[i].node));
  }
  for (PetscInt i = 0; i < d->nasets; i++) PetscCall(NodeIndex(b, d->asets[i].node, d->asets[i].src, "ASET", 0, "node", &d->asets[i].node));
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Finishing: sets */

typedef DeckSetLists SetLists;

static PetscErrorCode ListAdd(PetscInt **arr, PetscInt *cnt, PetscInt *cap, PetscInt v)
{
  PetscFunctionBeginUser;
  PetscCall(DeckGrow(sizeof(PetscInt), *cnt + 1, cap, (void **)arr));
  (*arr)[(*cnt)++] = v;
  PetscFunctionReturn(0);
}

/* Sort and remove duplicates of a list of indices in [0, range): nothing to do when it is
   strictly ascending (the usual set), marks when it is long, else a sort. */
static PetscErrorCode SortUnique(PetscInt *n, PetscInt a[], PetscInt range)
{
  PetscInt i = 1;

  PetscFunctionBeginUser;
  while (i < *n && a[i] > a[i - 1]) i++;
  if (i >= *n) PetscFunctionReturn(0);
  if (*n > range / 8) {
    PetscBool *mark;
    PetscCall(PetscCalloc1(PetscMax(range, 1), &mark));
    for (PetscInt k = 0; k < *n; k++) mark[a[k]] = PETSC_TRUE;
    *n = 0;
    for (PetscInt k = 0; k < range; k++)
      if (mark[k]) a[(*n)++] = k;
    PetscCall(PetscFree(mark));
  } else PetscCall(PetscSortRemoveDupsInt(n, a));
  PetscFunctionReturn(0);
}

/* Append a finished set (lists taken over; sorted unique here; element nodes added). */
static PetscErrorCode AddSet(DeckBuilder *b, PetscInt *cap, const char name[], SetLists *l, CmsDeckSource src)
{
  CmsDeck    *d = b->deck;
  CmsDeckSet *s;

  PetscFunctionBeginUser;
  if (l->ne) PetscCall(SortUnique(&l->ne, l->e, d->nelems));
  if (l->ne) {
    /* the nodes: the list's and those of the elements, marked, then collected in index order
       (sorted and unique without a sort) */
    PetscBool *mark;
    PetscInt   nn = 0;
    PetscCall(PetscCalloc1(PetscMax(d->nnodes, 1), &mark));
    for (PetscInt i = 0; i < l->nn; i++) mark[l->n[i]] = PETSC_TRUE;
    for (PetscInt i = 0; i < l->ne; i++)
      for (PetscInt k = d->elem_ptr[l->e[i]]; k < d->elem_ptr[l->e[i] + 1]; k++) mark[d->elem_nodes[k]] = PETSC_TRUE;
    for (PetscInt n = 0; n < d->nnodes; n++) nn += mark[n];
    PetscCall(DeckGrow(sizeof(PetscInt), nn, &l->cap_n, (void **)&l->n));
    l->nn = 0;
    for (PetscInt n = 0; n < d->nnodes; n++)
      if (mark[n]) l->n[l->nn++] = n;
    PetscCall(PetscFree(mark));
  } else if (l->nn) PetscCall(SortUnique(&l->nn, l->n, d->nnodes));
  PetscCall(DeckGrow(sizeof(*d->sets), d->nsets + 1, cap, (void **)&d->sets));
  s = &d->sets[d->nsets++];
  PetscCall(PetscMemzero(s, sizeof(*s)));
  PetscCall(PetscStrncpy(s->name, name, CMS_NAME_LEN));
  s->src    = src;
  s->nnodes = l->nn;
  s->nelems = l->ne;
  /* every set owns its own (possibly empty) allocations */
  PetscCall(PetscMalloc1(l->nn, &s->nodes));
  PetscCall(PetscMalloc1(l->ne, &s->elems));
  if (l->nn) PetscCall(PetscArraycpy(s->nodes, l->n, l->nn));
  if (l->ne) PetscCall(PetscArraycpy(s->elems, l->e, l->ne));
  PetscCall(PetscFree(l->n));
  PetscCall(PetscFree(l->e));
  PetscCall(PetscMemzero(l, sizeof(*l)));
  PetscFunctionReturn(0);
}

static int CompareSetName(const void *a, const void *c)
{
  return strcasecmp(((const CmsDeckSet *)a)->name, ((const CmsDeckSet *)c)->name);
}

static PetscErrorCode NastranImpliedSets(DeckBuilder *b, PetscInt *cap)
{
  CmsDeck *d = b->deck;
  SetLists *l = &b->lists;
  char     name[CMS_NAME_LEN];
  PetscInt *order, *sids, nsid;


  PetscFunctionBeginUser;
  /* pid:<PID>, by property index: one pass over the elements per property would be quadratic,
     so elements are bucketed first */
  {
    PetscInt *cnt, *start, *list;
    PetscCall(PetscCalloc1(d->nprops + 1, &cnt));
    PetscCall(PetscMalloc1(d->nprops + 1, &start));
    PetscCall(PetscMalloc1(d->nelems, &list));
    for (PetscInt e = 0; e < d->nelems; e++) cnt[d->elem_prop[e]]++;
    start[0] = 0;
    for (PetscInt p = 0; p < d->nprops; p++) start[p + 1] = start[p] + cnt[p];
    for (PetscInt p = 0; p < d->nprops; p++) cnt[p] = 0;
    for (PetscInt e = 0; e < d->nelems; e++) list[start[d->elem_prop[e]] + cnt[d->elem_prop[e]]++] = e;
    for (PetscInt p = 0; p < d->nprops; p++) {
      for (PetscInt k = start[p]; k < start[p + 1]; k++) PetscCall(ListAdd(&l->e, &l->ne, &l->cap_e, list[k]));
      snprintf(name, sizeof(name), "pid:%" PetscInt_FMT, d->props[p].id);
      PetscCall(AddSet(b, cap, name, l, d->props[p].src));
    }
    /* mat:<MID>: elements whose property's MID (MID1) is the material */
    for (PetscInt m = 0; m < d->nmats; m++) {
      for (PetscInt p = 0; p < d->nprops; p++)
        if (d->props[p].mat == m)
          for (PetscInt k = start[p]; k < start[p + 1]; k++) PetscCall(ListAdd(&l->e, &l->ne, &l->cap_e, list[k]));
      snprintf(name, sizeof(name), "mat:%" PetscInt_FMT, d->mats[m].id);
      PetscCall(AddSet(b, cap, name, l, d->mats[m].src));
    }
    PetscCall(PetscFree(cnt));
    PetscCall(PetscFree(start));
    PetscCall(PetscFree(list));
  }
  /* spc:<SID> (SPC/SPC1; GRID PS entries have sid 0 and form no set) and SPCADD unions */
  PetscCall(PetscFree(b->fin_a));
  PetscCall(PetscMalloc1(d->nspcs + b->nspcadd, &b->fin_a));
  sids = b->fin_a;
  nsid = 0;
  for (PetscInt i = 0; i < d->nspcs; i++)
    if (d->spcs[i].sid > 0) sids[nsid++] = d->spcs[i].sid;
  for (PetscInt i = 0; i < b->nspcadd; i++) sids[nsid++] = b->spcadd[2 * i];
  PetscCall(PetscSortRemoveDupsInt(&nsid, sids));
  PetscCall(PetscFree(b->fin_b));
  PetscCall(PetscMalloc1(d->nspcs, &b->fin_b));
  order = b->fin_b;
  {
    PetscInt *key;
    PetscCall(PetscMalloc1(d->nspcs, &key));
    for (PetscInt i = 0; i < d->nspcs; i++) key[i] = d->spcs[i].sid, order[i] = i;
    PetscCall(PetscSortIntWithArray(d->nspcs, key, order));
    PetscCall(PetscFree(key));
  }
  for (PetscInt s = 0; s < nsid; s++) {
    CmsDeckSource src = {-1, 0};
    PetscBool     from_add = PETSC_FALSE;
    /* members: the SID itself and, if it is an SPCADD, the SIDs it combines (one level, as
       Nastran's SPCADD may not reference another SPCADD) */
    for (PetscInt i = 0; i < b->nspcadd; i++) {
      PetscInt member = b->spcadd[2 * i + 1], found = 0;
      if (b->spcadd[2 * i] != sids[s]) continue;
      from_add = PETSC_TRUE;
      src      = b->spcadd_src[i];
      for (PetscInt k = 0; k < b->nspcadd; k++) DeckCheck(b, b->spcadd[2 * k] != member, b->spcadd_src[i], "SPCADD %" PetscInt_FMT ": references SPCADD %" PetscInt_FMT " (an SPCADD may only combine SPC/SPC1 sets)", sids[s], member);
      for (PetscInt k = 0; k < d->nspcs; k++)
        if (d->spcs[order[k]].sid == member) {
          PetscCall(ListAdd(&l->n, &l->nn, &l->cap_n, d->spcs[order[k]].node));
          found++;
        }
      DeckCheck(b, found, b->spcadd_src[i], "SPCADD %" PetscInt_FMT ": set %" PetscInt_FMT " has no SPC or SPC1 entries", sids[s], member);
    }
    {
      PetscInt lo = 0, hi = d->nspcs;
      /* lower bound of sids[s] in the sorted order */
      while (lo < hi) {
        PetscInt mid = (lo + hi) / 2;
        if (d->spcs[order[mid]].sid < sids[s]) lo = mid + 1;
        else hi = mid;
      }
      for (PetscInt k = lo; k < d->nspcs && d->spcs[order[k]].sid == sids[s]; k++) {
        DeckCheck(b, !from_add, d->spcs[order[k]].src, "SPC %" PetscInt_FMT ": the set id is also an SPCADD", sids[s]);
        if (src.file < 0) src = d->spcs[order[k]].src;
        PetscCall(ListAdd(&l->n, &l->nn, &l->cap_n, d->spcs[order[k]].node));
      }
    }
    snprintf(name, sizeof(name), "spc:%" PetscInt_FMT, sids[s]);
    PetscCall(AddSet(b, cap, name, l, src));
  }
  PetscCall(PetscFree(b->fin_b));
  PetscCall(PetscFree(b->fin_a));
  if (d->nasets) {
    for (PetscInt i = 0; i < d->nasets; i++) PetscCall(ListAdd(&l->n, &l->nn, &l->cap_n, d->asets[i].node));
    PetscCall(AddSet(b, cap, "aset", l, d->asets[0].src));
  }
  for (PetscInt i = 0; i < d->nrbe2; i++) {
    for (PetscInt j = 0; j < d->rbe2[i].ndep; j++) PetscCall(ListAdd(&l->n, &l->nn, &l->cap_n, d->rbe2[i].dep[j]));
    snprintf(name, sizeof(name), "rbe2:%" PetscInt_FMT, d->rbe2[i].id);
    PetscCall(AddSet(b, cap, name, l, d->rbe2[i].src));
  }
  for (PetscInt i = 0; i < d->nrbe3; i++) {
    for (PetscInt j = 0; j < d->rbe3[i].n; j++) PetscCall(ListAdd(&l->n, &l->nn, &l->cap_n, d->rbe3[i].nodes[j]));
    snprintf(name, sizeof(name), "rbe3:%" PetscInt_FMT, d->rbe3[i].id);
    PetscCall(AddSet(b, cap, name, l, d->rbe3[i].src));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode AbaqusImpliedSets(DeckBuilder *b, PetscInt *cap)
{
  CmsDeck *d = b->deck;
  SetLists *l = &b->lists;
  char     name[CMS_NAME_LEN];

  PetscFunctionBeginUser;
  for (PetscInt p = 0; p < d->nprops; p++) {
    for (PetscInt e = 0; e < d->nelems; e++)
      if (d->elem_prop[e] == p) PetscCall(ListAdd(&l->e, &l->ne, &l->cap_e, e));
    snprintf(name, sizeof(name), "section:%" PetscInt_FMT, d->props[p].id);
    PetscCall(AddSet(b, cap, name, l, d->props[p].src));
  }
  for (PetscInt m = 0; m < d->nmats; m++) {
    for (PetscInt e = 0; e < d->nelems; e++)
      if (d->props[d->elem_prop[e]].mat == m) PetscCall(ListAdd(&l->e, &l->ne, &l->cap_e, e));
    snprintf(name, sizeof(name), "mat:%.240s", d->mats[m].name);
    PetscCall(AddSet(b, cap, name, l, d->mats[m].src));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode DeckFinishSets(DeckBuilder *b)
{
  CmsDeck *d   = b->deck;
  PetscInt cap = 0;
  SetLists *l  = &b->lists;

  PetscFunctionBeginUser;
  /* named sets read from the deck (Abaqus *NSET and *ELSET, Nastran SET1 as "set1:<SID>") */
  for (PetscInt s = 0; s < b->nbsets; s++) {
    DeckBSet *bs = &b->bsets[s];
    for (PetscInt i = 0; i < bs->nn; i++) {
      PetscInt idx;
      PetscCall(CmsDeckFindNode(d, bs->nid[i], &idx));
      DeckCheck(b, idx >= 0, bs->src, "set %s: node %" PetscInt_FMT " is not defined", bs->name, bs->nid[i]);
      PetscCall(ListAdd(&l->n, &l->nn, &l->cap_n, idx));
    }
    for (PetscInt i = 0; i < bs->ne; i++) {
      PetscInt idx;
      PetscCall(CmsDeckFindElem(d, bs->eid[i], &idx));
      DeckCheck(b, idx >= 0, bs->src, "set %s: element %" PetscInt_FMT " is not defined (or not a supported element)", bs->name, bs->eid[i]);
      PetscCall(ListAdd(&l->e, &l->ne, &l->cap_e, idx));
    }
    PetscCall(AddSet(b, &cap, bs->name, l, bs->src));
  }
  if (d->format == CMS_DECK_NASTRAN) PetscCall(NastranImpliedSets(b, &cap));
  else PetscCall(AbaqusImpliedSets(b, &cap));
  if (d->nsets) qsort(d->sets, (size_t)d->nsets, sizeof(CmsDeckSet), CompareSetName);
  for (PetscInt s = 1; s < d->nsets; s++) DeckCheck(b, strcasecmp(d->sets[s].name, d->sets[s - 1].name), d->sets[s].src, "set name \"%s\" is used twice (it is also an implied set name)", d->sets[s].name);
  PetscFunctionReturn(0);
}

PetscErrorCode DeckBuilderDestroy(DeckBuilder *b)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(b->h_node));
  PetscCall(PetscFree(b->h_elem));
  PetscCall(PetscFree(b->h_prop));
  PetscCall(PetscFree(b->h_mat));
  PetscCall(PetscFree(b->h_coord));
  PetscCall(PetscFree(b->h_mass));
  PetscCall(PetscFree(b->h_rbe2));
  PetscCall(PetscFree(b->h_rbe3));
  PetscCall(PetscFree(b->prop_by_id));
  PetscCall(PetscFree(b->mat_by_id));
  PetscCall(PetscFree(b->coord_by_id));
  for (PetscInt s = 0; s < b->nbsets; s++) {
    PetscCall(PetscFree(b->bsets[s].nid));
    PetscCall(PetscFree(b->bsets[s].eid));
  }
  PetscCall(PetscFree(b->bsets));
  PetscCall(PetscFree(b->sections));
  PetscCall(PetscFree(b->spcadd));
  PetscCall(PetscFree(b->spcadd_src));
  PetscCall(PetscFree(b->beam_offt));
  PetscCall(PetscFree(b->lists.n));
  PetscCall(PetscFree(b->lists.e));
  PetscCall(PetscFree(b->fin_a));
  PetscCall(PetscFree(b->fin_b));
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Public entry points */

PetscErrorCode CmsDeckLoad(const char path[], CmsDeck *deck)
{
  const char *dot;
  static const char *const nastran_ext[] = {".bdf", ".dat", ".nas", ".blk", ".bulk", ".fem", ".nastran"};

  PetscFunctionBeginUser;
  PetscCheck(path && deck, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "CmsDeckLoad: NULL argument");
  dot = strrchr(path, '.');
  if (dot && !strchr(dot, '/')) {
    if (!strcasecmp(dot, ".inp")) {
      PetscCall(CmsDeckLoadAbaqus(path, deck));
      PetscFunctionReturn(0);
    }
    for (size_t k = 0; k < sizeof(nastran_ext) / sizeof(nastran_ext[0]); k++)
      if (!strcasecmp(dot, nastran_ext[k])) {
        PetscCall(CmsDeckLoadNastran(path, deck));
        PetscFunctionReturn(0);
      }
  }
  SETERRQ(PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s: unknown deck format (Nastran bulk data: .bdf .dat .nas .blk .bulk .fem .nastran; Abaqus/CalculiX: .inp)", path);
}

PetscErrorCode CmsDeckDestroy(CmsDeck *deck)
{
  PetscFunctionBeginUser;
  if (!deck) PetscFunctionReturn(0);
  PetscCall(PetscFree(deck->files));
  PetscCall(PetscFree(deck->node_id));
  PetscCall(PetscFree(deck->node_x));
  PetscCall(PetscFree(deck->node_cp));
  PetscCall(PetscFree(deck->node_cd));
  PetscCall(PetscFree(deck->node_T));
  PetscCall(PetscFree(deck->node_ps));
  PetscCall(PetscFree(deck->node_src));
  PetscCall(PetscFree(deck->coords));
  PetscCall(PetscFree(deck->elem_id));
  PetscCall(PetscFree(deck->elem_type));
  PetscCall(PetscFree(deck->elem_kind));
  PetscCall(PetscFree(deck->elem_ptr));
  PetscCall(PetscFree(deck->elem_nodes));
  PetscCall(PetscFree(deck->elem_prop));
  PetscCall(PetscFree(deck->elem_flip));
  PetscCall(PetscFree(deck->elem_src));
  PetscCall(PetscFree(deck->beams));
  PetscCall(PetscFree(deck->props));
  PetscCall(PetscFree(deck->mats));
  PetscCall(PetscFree(deck->masses));
  for (PetscInt i = 0; i < deck->nrbe2 && deck->rbe2; i++) PetscCall(PetscFree(deck->rbe2[i].dep));
  PetscCall(PetscFree(deck->rbe2));
  for (PetscInt i = 0; i < deck->nrbe3 && deck->rbe3; i++) {
    PetscCall(PetscFree(deck->rbe3[i].nodes));
    PetscCall(PetscFree(deck->rbe3[i].w));
    PetscCall(PetscFree(deck->rbe3[i].comp));
  }
  PetscCall(PetscFree(deck->rbe3));
  PetscCall(PetscFree(deck->spcs));
  PetscCall(PetscFree(deck->asets));
  for (PetscInt s = 0; s < deck->nsets && deck->sets; s++) {
    PetscCall(PetscFree(deck->sets[s].nodes));
    PetscCall(PetscFree(deck->sets[s].elems));
  }
  PetscCall(PetscFree(deck->sets));
  PetscCall(PetscFree(deck->skips));
  PetscCall(PetscFree(deck->node_by_id));
  PetscCall(PetscFree(deck->elem_by_id));
  PetscCall(PetscMemzero(deck, sizeof(*deck)));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckView(const CmsDeck *deck, PetscViewer viewer)
{
  PetscInt nkind[CMS_DECK_NKINDS] = {0};

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < deck->nelems; e++) nkind[deck->elem_kind[e]]++;
  PetscCall(PetscViewerASCIIPrintf(viewer, "deck %s (%s, %" PetscInt_FMT " file%s)\n", deck->nfiles ? deck->files[0] : "?", deck->format == CMS_DECK_NASTRAN ? "Nastran bulk data" : "Abaqus/CalculiX input", deck->nfiles, deck->nfiles == 1 ? "" : "s"));
  PetscCall(PetscViewerASCIIPrintf(viewer, "  nodes %" PetscInt_FMT ", coordinate systems %" PetscInt_FMT ", elements %" PetscInt_FMT ":", deck->nnodes, deck->ncoords, deck->nelems));
  for (PetscInt k = 0; k < CMS_DECK_NKINDS; k++)
    if (nkind[k]) PetscCall(PetscViewerASCIIPrintf(viewer, " %s %" PetscInt_FMT, CmsDeckElemKindNames[k], nkind[k]));
  PetscCall(PetscViewerASCIIPrintf(viewer, "\n  properties %" PetscInt_FMT ", materials %" PetscInt_FMT ", point masses %" PetscInt_FMT ", RBE2 %" PetscInt_FMT ", RBE3 %" PetscInt_FMT ", constrained node entries %" PetscInt_FMT ", boundary (ASET) entries %" PetscInt_FMT ", sets %" PetscInt_FMT "\n", deck->nprops, deck->nmats, deck->nmasses, deck->nrbe2, deck->nrbe3, deck->nspcs, deck->nasets, deck->nsets));
  if (deck->nflipped) PetscCall(PetscViewerASCIIPrintf(viewer, "  %" PetscInt_FMT " elements numbered with a negative volume were mirrored\n", deck->nflipped));
  if (deck->nsubstituted) PetscCall(PetscViewerASCIIPrintf(viewer, "  %" PetscInt_FMT " elements of reduced-integration or incompatible-mode types read as full-integration elements\n", deck->nsubstituted));
  if (deck->nduplicates) PetscCall(PetscViewerASCIIPrintf(viewer, "  %" PetscInt_FMT " identical duplicate entries ignored\n", deck->nduplicates));
  if (deck->coupmass >= 0) PetscCall(PetscViewerASCIIPrintf(viewer, "  PARAM,COUPMASS,%" PetscInt_FMT "\n", deck->coupmass));
  if (deck->has_wtmass) PetscCall(PetscViewerASCIIPrintf(viewer, "  PARAM,WTMASS,%g\n", (double)deck->wtmass));
  if (deck->case_spc >= 0) PetscCall(PetscViewerASCIIPrintf(viewer, "  case control SPC = %" PetscInt_FMT "\n", deck->case_spc));
  for (PetscInt i = 0; i < deck->nskips; i++) {
    char where[PETSC_MAX_PATH_LEN + 32];
    PetscCall(CmsDeckSourceString(deck, deck->skips[i].first, where, sizeof(where)));
    PetscCall(PetscViewerASCIIPrintf(viewer, "  skipped %s x %" PetscInt_FMT " (first at %s)\n", deck->skips[i].name, deck->skips[i].count, where));
  }
  PetscFunctionReturn(0);
}
