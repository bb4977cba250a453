/* Reader for Nastran bulk data (docs/user/format-nastran.md), serial.

   Each file is read whole. Lines are split into card images: free field (a comma in the line),
   small field (8-column fields) or large field (16-column fields, name or continuation marked
   with '*'); a line whose first field is blank or starts with '+' or '*' continues the card
   above it. Every card is flattened into one list of data fields (8 per small-field line or
   free-field line, 4 per large-field line) and handed to the handler of its name when the next
   card starts. Entities are stored with file ids; the finishing passes (deck.c and below)
   resolve coordinate systems, THRU ranges, cross-references and the Gmsh node order. */
#include <ctype.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "deck_impl.h"

#define NAS_NAME_LEN   16
#define NAS_BLANK_INT  PETSC_MIN_INT /* GRID CP/CD/PS left blank: GRDSET default */
#define NAS_MAX_ID     999999999     /* Nastran ids are at most 8 digits; one more is tolerated */
#define NAS_RANGE_MARK (-1)          /* in a node list: -lo, hi follow as a THRU range */

/* One data field of the current card: text (trimmed) in the card's pool, and its line. */
typedef struct {
  PetscInt   off, len, line;
  char       kind; /* typed value, parsed once (FParse): 0 not yet, 'B' blank, 'I' integer, 'R' real, 'S' text */
  PetscInt64 iv;
  PetscReal  rv;
} NasField;

/* A THRU range of node ids (SPC1, ASET1, SET1) expanded over the nodes that exist. */
typedef struct {
  PetscInt      kind; /* 0 SPC1, 1 ASET1, 2 SET1 */
  PetscInt      sid, mask, lo, hi;
  CmsDeckSource src;
} NasRange;

typedef struct {
  DeckBuilder *b;
  CmsDeck     *d;
  /* the card being assembled */
  char          name[NAS_NAME_LEN];
  CmsDeckSource src;
  PetscBool     open;
  NasField     *f; /* f[0] unused (the name), data fields f[1 .. nf-1] */
  PetscInt      nf, cap_f;
  char         *pool;
  PetscInt      npool, cap_pool;
  /* a line with its tabs expanded */
  char    *line;
  PetscInt cap_line;
  /* include stack: canonical paths of the files being read */
  PetscInt depth;
  char     stack[CMS_DECK_MAX_INCLUDE_DEPTH + 1][PETSC_MAX_PATH_LEN];
  PetscBool ended; /* ENDDATA */
  /* GRDSET defaults */
  PetscBool has_grdset;
  PetscInt  grdset_cp, grdset_cd, grdset_ps;
  NasRange *ranges;
  PetscInt  nranges, cap_ranges;
  /* scratch lists of the current card */
  PetscInt  *tmp_i, *tmp_c, ntmp, cap_tmp_i, cap_tmp_c, cap_tmp_r;
  PetscReal *tmp_r;
} NasReader;

/* ---------------------------------------------------------------------------------------
   Field access */

static inline const char *FText(const NasReader *rd, PetscInt i)
{
  return rd->pool + rd->f[i].off;
}

static inline PetscBool FBlank(const NasReader *rd, PetscInt i)
{
  return (PetscBool)(i >= rd->nf || rd->f[i].len == 0);
}

/* The card's id (field 2) for messages, as written. */
static const char *CardId(const NasReader *rd, char buf[40])
{
  if (FBlank(rd, 1)) return "";
  snprintf(buf, 40, " %.*s", (int)PetscMin(rd->f[1].len, 30), FText(rd, 1));
  return buf;
}

/* Format "<file>:<line>: <CARD> <id>: field <i>: " + message. */
static void NasFormat(NasReader *rd, PetscInt field, const char *fmt, ...) PETSC_ATTRIBUTE_FORMAT(3, 4);
static void NasFormat(NasReader *rd, PetscInt field, const char *fmt, ...)
{
  DeckBuilder  *b   = rd->b;
  CmsDeckSource src = rd->src;
  char          id[40];
  size_t        n;
  va_list       ap;

  if (field > 0 && field < rd->nf) src.line = rd->f[field].line;
  n = (size_t)snprintf(b->msg, sizeof(b->msg), "%s:%" PetscInt_FMT ": %s%s: ", rd->d->files[src.file], src.line, rd->name, CardId(rd, id));
  if (n >= sizeof(b->msg)) return;
  if (field > 0) {
    n += (size_t)snprintf(b->msg + n, sizeof(b->msg) - n, "field %" PetscInt_FMT " (%s line, column field %" PetscInt_FMT "): ", field, field <= 8 ? "first" : "continuation", (field - 1) % 8 + 2);
    if (n >= sizeof(b->msg)) return;
  }
  va_start(ap, fmt);
  vsnprintf(b->msg + n, sizeof(b->msg) - n, fmt, ap);
  va_end(ap);
}

#define NasCheck(rd, cond, field, ...) \
  do { \
    if (PetscUnlikely(!(cond))) { \
      NasFormat((rd), (field), __VA_ARGS__); \
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s", (rd)->b->msg); \
    } \
  } while (0)

static void Printable(const char *s, PetscInt n, char out[48])
{
  PetscInt k = 0;
  for (PetscInt i = 0; i < n && k < 40; i++) out[k++] = isprint((unsigned char)s[i]) ? s[i] : '?';
  if (n > 40) out[k++] = '.', out[k++] = '.', out[k++] = '.';
  out[k] = 0;
}

/* Field i as printable text, for messages (evaluated only when a check fails). */
static const char *FTok(const NasReader *rd, PetscInt i, char out[48])
{
  Printable(rd->pool + rd->f[i].off, rd->f[i].len, out);
  return out;
}

/* Integer: [+-]digits. */
static PetscBool ParseInt(const char *s, PetscInt n, PetscInt64 *v)
{
  PetscInt   i   = 0;
  PetscBool  neg = PETSC_FALSE;
  PetscInt64 val = 0;

  if (n > 0 && (s[0] == '+' || s[0] == '-')) neg = (PetscBool)(s[i++] == '-');
  if (i >= n) return PETSC_FALSE;
  for (; i < n; i++) {
    const unsigned d = (unsigned)(s[i] - '0');
    if (d > 9 || val > 100000000000LL) return PETSC_FALSE;
    val = 10 * val + d;
  }
  *v = neg ? -val : val;
  return PETSC_TRUE;
}

/* Nastran real: [+-] mantissa with a decimal point and at least one digit, optional exponent
   E/D [+-] digits or a bare sign and digits ("1.-3", "7.+4"); also a mantissa without point
   when an exponent letter follows ("1E3"). Integers are not reals. */
static PetscBool ParseReal(const char *s, PetscInt n, PetscReal *v)
{
  char      buf[64];
  PetscInt  i = 0, k = 0, ndig = 0;
  PetscBool point = PETSC_FALSE, expo = PETSC_FALSE, letter = PETSC_FALSE;
  char     *end;
  double    val;

  if (n <= 0 || n > 40) return PETSC_FALSE;
  if (s[i] == '+' || s[i] == '-') buf[k++] = s[i++];
  for (; i < n; i++) {
    char c = s[i];
    if (c >= '0' && c <= '9') buf[k++] = c, ndig++;
    else if (c == '.' && !point) buf[k++] = c, point = PETSC_TRUE;
    else break;
  }
  if (!ndig) return PETSC_FALSE;
  if (i < n) {
    char c = (char)toupper((unsigned char)s[i]);
    PetscInt nexp = 0;
    if (c == 'E' || c == 'D') i++, letter = PETSC_TRUE;
    else if (c != '+' && c != '-') return PETSC_FALSE;
    buf[k++] = 'e';
    expo     = PETSC_TRUE;
    if (i < n && (s[i] == '+' || s[i] == '-')) buf[k++] = s[i++];
    for (; i < n; i++) {
      if (s[i] < '0' || s[i] > '9') return PETSC_FALSE;
      buf[k++] = s[i];
      nexp++;
    }
    if (!nexp) return PETSC_FALSE;
  }
  if (!point && (!expo || !letter)) return PETSC_FALSE;
  buf[k] = 0;
  if (DeckFastReal(buf, k, v)) return PETSC_TRUE;
  val = strtod(buf, &end);
  if (*end || !isfinite(val)) return PETSC_FALSE;
  *v = (PetscReal)val;
  return PETSC_TRUE;
}

/* The typed value of field i, parsed once per card (the handlers and CardHash share it). */
static char FParse(NasReader *rd, PetscInt i)
{
  NasField *f = &rd->f[i];
  if (!f->kind) {
    const char *t = rd->pool + f->off;
    if (!f->len) f->kind = 'B';
    else if (ParseInt(t, f->len, &f->iv)) f->kind = 'I';
    else if (ParseReal(t, f->len, &f->rv)) f->kind = 'R';
    else f->kind = 'S';
  }
  return f->kind;
}

/* Integer field in [lo, hi]; blank gives def (or is an error when required). */
static PetscErrorCode FInt(NasReader *rd, PetscInt i, const char *what, PetscBool required, PetscInt def, PetscInt64 lo, PetscInt64 hi, PetscInt *v)
{
  PetscInt64 val;
  char       tok[48];

  PetscFunctionBeginUser;
  if (FBlank(rd, i)) {
    NasCheck(rd, !required, i < rd->nf ? i : 0, "%s is required (field %" PetscInt_FMT " is blank)", what, i);
    *v = def;
    PetscFunctionReturn(0);
  }
  if (FParse(rd, i) != 'I') {
    NasCheck(rd, rd->f[i].kind != 'R', i, "%s must be an integer, found the real '%s'", what, FTok(rd, i, tok));
    NasCheck(rd, PETSC_FALSE, i, "%s: expected an integer, found '%s'", what, FTok(rd, i, tok));
  }
  val = rd->f[i].iv;
  NasCheck(rd, val >= lo && val <= hi, i, "%s = %s out of range [%" PetscInt64_FMT ", %" PetscInt64_FMT "]", what, FTok(rd, i, tok), lo, hi);
  *v = (PetscInt)val;
  PetscFunctionReturn(0);
}

/* Real field; blank gives def (or is an error when required). */
static PetscErrorCode FReal(NasReader *rd, PetscInt i, const char *what, PetscBool required, PetscReal def, PetscReal *v)
{
  char tok[48];

  PetscFunctionBeginUser;
  if (FBlank(rd, i)) {
    NasCheck(rd, !required, i < rd->nf ? i : 0, "%s is required (field %" PetscInt_FMT " is blank)", what, i);
    *v = def;
    PetscFunctionReturn(0);
  }
  if (FParse(rd, i) != 'R') {
    NasCheck(rd, rd->f[i].kind != 'I', i, "%s must be a real (with a decimal point), found the integer '%s'", what, FTok(rd, i, tok));
    NasCheck(rd, PETSC_FALSE, i, "%s: expected a real number, found '%s'", what, FTok(rd, i, tok));
  }
  *v = rd->f[i].rv;
  PetscFunctionReturn(0);
}

/* Component field (digits 1-6, or blank). */
static PetscErrorCode FComp(NasReader *rd, PetscInt i, const char *what, PetscBool required, PetscInt *mask)
{
  char tok[48];

  PetscFunctionBeginUser;
  *mask = 0;
  if (FBlank(rd, i)) {
    NasCheck(rd, !required, i < rd->nf ? i : 0, "%s is required (field %" PetscInt_FMT " is blank)", what, i);
    PetscFunctionReturn(0);
  }
  NasCheck(rd, !(rd->f[i].len == 1 && FText(rd, i)[0] == '0'), i, "%s = 0 (scalar points) is not supported", what);
  NasCheck(rd, DeckComponents(FText(rd, i), rd->f[i].len, PETSC_FALSE, mask), i, "%s: expected component digits 1-6 (e.g. 123456), found '%s'", what, FTok(rd, i, tok));
  PetscFunctionReturn(0);
}

static PetscBool FIsWord(const NasReader *rd, PetscInt i, const char *word)
{
  size_t n = strlen(word);
  return (PetscBool)(!FBlank(rd, i) && (size_t)rd->f[i].len == n && !strncasecmp(FText(rd, i), word, n));
}

/* Non-blank fields past the card's last field are errors (a shifted field is never dropped). */
static PetscErrorCode FMax(NasReader *rd, PetscInt last)
{
  PetscFunctionBeginUser;
  for (PetscInt i = last + 1; i < rd->nf; i++) {
    char tok[48];
    if (FBlank(rd, i)) continue;
    Printable(FText(rd, i), rd->f[i].len, tok);
    NasCheck(rd, PETSC_FALSE, i, "unexpected value '%s' (%s has %" PetscInt_FMT " fields)", tok, rd->name, last);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode FZero(NasReader *rd, PetscInt i, const char *what, const char *why)
{
  PetscReal v;

  PetscFunctionBeginUser;
  PetscCall(FReal(rd, i, what, PETSC_FALSE, 0.0, &v));
  NasCheck(rd, v == 0.0, i, "%s = %g is not supported: %s", what, (double)v, why);
  PetscFunctionReturn(0);
}

/* Hash of the card's typed values (numbers by value, text upper-case; trailing blanks
   ignored), so that an identical duplicate written differently ("1." vs "1.0") is recognized. */
static uint64_t CardHash(NasReader *rd)
{
  uint64_t h    = DeckHash(DECK_HASH_INIT, rd->name, strlen(rd->name));
  PetscInt last = rd->nf - 1;

  while (last > 0 && FBlank(rd, last)) last--;
  for (PetscInt i = 1; i <= last; i++) {
    const char *s   = FText(rd, i);
    PetscInt    n   = rd->f[i].len;
    char        tag = FParse(rd, i);
    if (tag == 'B') {
      h = DeckHashWord(h, (uint64_t)tag);
    } else if (tag == 'I') {
      h = DeckHashWord(DeckHashWord(h, (uint64_t)tag), (uint64_t)rd->f[i].iv);
    } else if (tag == 'R') {
      PetscReal rv = rd->f[i].rv;
      uint64_t  w;
      if (rv == 0) rv = 0; /* -0.0 == 0.0 */
      memcpy(&w, &rv, sizeof(w));
      h = DeckHashWord(DeckHashWord(h, (uint64_t)tag), w);
    } else {
      h = DeckHash(h, &tag, 1);
      for (PetscInt k = 0; k < n; k++) {
        char c = (char)toupper((unsigned char)s[k]);
        h      = DeckHash(h, &c, 1);
      }
    }
  }
  return h;
}

static inline PetscInt64 IdMax(void)
{
  return PetscMin((PetscInt64)NAS_MAX_ID, (PetscInt64)PETSC_MAX_INT / 4);
}

/* A list of ids from field `first` on, with "THRU" ranges: ids > 0 appended to *list; a range
   is appended as NAS_RANGE_MARK, lo, hi. Stops at a blank field (end) when stop_blank. */
static PetscErrorCode IdList(NasReader *rd, PetscInt first, PetscInt last, const char *what, PetscInt **list, PetscInt *n, PetscInt *cap)
{
  PetscFunctionBeginUser;
  for (PetscInt i = first; i <= last && i < rd->nf; i++) {
    PetscInt id;
    if (FBlank(rd, i)) continue;
    NasCheck(rd, !FIsWord(rd, i, "THRU"), i, "THRU without a first %s before it", what);
    PetscCall(FInt(rd, i, what, PETSC_TRUE, 0, 1, IdMax(), &id));
    if (i + 2 <= last && i + 2 < rd->nf && FIsWord(rd, i + 1, "THRU")) {
      PetscInt hi;
      PetscCall(FInt(rd, i + 2, "THRU upper bound", PETSC_TRUE, 0, 1, IdMax(), &hi));
      NasCheck(rd, hi >= id, i + 2, "THRU range %" PetscInt_FMT " THRU %" PetscInt_FMT " is empty", id, hi);
      PetscCall(DeckGrow(sizeof(PetscInt), *n + 3, cap, (void **)list));
      (*list)[(*n)++] = NAS_RANGE_MARK;
      (*list)[(*n)++] = id;
      (*list)[(*n)++] = hi;
      i += 2;
      continue;
    }
    NasCheck(rd, !(i + 1 < rd->nf && FIsWord(rd, i + 1, "THRU")), i + 1, "THRU needs an upper bound after it");
    PetscCall(DeckGrow(sizeof(PetscInt), *n + 1, cap, (void **)list));
    (*list)[(*n)++] = id;
  }
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Card handlers */

static PetscErrorCode CardGrid(NasReader *rd)
{
  PetscInt  id, cp, cd, ps = NAS_BLANK_INT, seid;
  PetscReal x[3];

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 8));
  PetscCall(FInt(rd, 1, "ID", PETSC_TRUE, 0, 1, IdMax(), &id));
  PetscCall(FInt(rd, 2, "CP", PETSC_FALSE, NAS_BLANK_INT, 0, IdMax(), &cp));
  for (PetscInt k = 0; k < 3; k++) PetscCall(FReal(rd, 3 + k, k == 0 ? "X1" : (k == 1 ? "X2" : "X3"), PETSC_FALSE, 0.0, &x[k]));
  PetscCall(FInt(rd, 6, "CD", PETSC_FALSE, NAS_BLANK_INT, -1, IdMax(), &cd));
  NasCheck(rd, cd != -1, 6, "CD = -1 (fluid grid point) is not supported");
  if (!FBlank(rd, 7)) PetscCall(FComp(rd, 7, "PS", PETSC_FALSE, &ps));
  PetscCall(FInt(rd, 8, "SEID", PETSC_FALSE, 0, 0, IdMax(), &seid));
  NasCheck(rd, seid == 0, 8, "SEID = %" PetscInt_FMT ": superelements are not supported", seid);
  PetscCall(DeckAddNode(rd->b, id, x, cp, cd, ps, rd->src, CardHash(rd)));
  PetscFunctionReturn(0);
}

static PetscErrorCode CardGrdset(NasReader *rd)
{
  PetscInt seid;

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 8));
  NasCheck(rd, !rd->has_grdset, 0, "GRDSET given twice");
  PetscCall(FInt(rd, 2, "CP", PETSC_FALSE, 0, 0, IdMax(), &rd->grdset_cp));
  PetscCall(FInt(rd, 6, "CD", PETSC_FALSE, 0, 0, IdMax(), &rd->grdset_cd));
  PetscCall(FComp(rd, 7, "PS", PETSC_FALSE, &rd->grdset_ps));
  PetscCall(FInt(rd, 8, "SEID", PETSC_FALSE, 0, 0, 0, &seid));
  rd->has_grdset = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* CORD2R/C/S CID RID A1 A2 A3 B1 B2 B3 / C1 C2 C3: the points A, B, C in RID's coordinates are
   kept in origin (A) and R[0..5] (B, C) until DeckResolveCoords. */
static PetscErrorCode CardCord2(NasReader *rd, CmsDeckCoordType type)
{
  CmsDeckCoord c;
  PetscReal    p[9];

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 11));
  PetscCall(PetscMemzero(&c, sizeof(c)));
  c.type = type;
  c.src  = rd->src;
  PetscCall(FInt(rd, 1, "CID", PETSC_TRUE, 0, 1, IdMax(), &c.id));
  PetscCall(FInt(rd, 2, "RID", PETSC_FALSE, 0, 0, IdMax(), &c.rid));
  for (PetscInt k = 0; k < 9; k++) {
    static const char *names[9] = {"A1", "A2", "A3", "B1", "B2", "B3", "C1", "C2", "C3"};
    PetscCall(FReal(rd, 3 + k, names[k], PETSC_FALSE, 0.0, &p[k]));
  }
  NasCheck(rd, c.rid != c.id, 2, "RID = CID = %" PetscInt_FMT ": a system cannot be defined in itself", c.id);
  for (PetscInt k = 0; k < 3; k++) c.origin[k] = p[k];
  for (PetscInt k = 0; k < 6; k++) c.R[k] = p[3 + k];
  PetscCall(DeckAddCoord(rd->b, &c, CardHash(rd)));
  PetscFunctionReturn(0);
}

/* Solid elements: EID PID G1 ... with nv vertices and nmid optional mid-side nodes. */
static PetscErrorCode CardSolid(NasReader *rd, CmsDeckElemKind kind, PetscInt nv, PetscInt nmid, CmsElemType lin, CmsElemType quad)
{
  PetscInt eid, pid, nodes[CMS_ELEM_MAX_NODES], ngiven = 0;

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 2 + nv + nmid));
  PetscCall(FInt(rd, 1, "EID", PETSC_TRUE, 0, 1, IdMax(), &eid));
  PetscCall(FInt(rd, 2, "PID", PETSC_FALSE, eid, 1, IdMax(), &pid));
  for (PetscInt k = 0; k < nv; k++) PetscCall(FInt(rd, 3 + k, "vertex node", PETSC_TRUE, 0, 1, IdMax(), &nodes[k]));
  for (PetscInt k = 0; k < nmid; k++)
    if (!FBlank(rd, 3 + nv + k)) ngiven++;
  if (kind == CMS_DECK_CPENTA) NasCheck(rd, ngiven == 0, 0, "CPENTA with mid-side nodes (the 15-node wedge) is not in flexcms' element library (wedge6 only)");
  NasCheck(rd, ngiven == 0 || ngiven == nmid, 0, "%" PetscInt_FMT " of the %" PetscInt_FMT " mid-side nodes given: an element has all of them or none", ngiven, nmid);
  for (PetscInt k = 0; k < ngiven; k++) PetscCall(FInt(rd, 3 + nv + k, "mid-side node", PETSC_TRUE, 0, 1, IdMax(), &nodes[nv + k]));
  PetscCall(DeckAddElem(rd->b, eid, kind, ngiven ? quad : lin, pid, nv + ngiven, nodes, rd->src, CardHash(rd), NULL));
  PetscFunctionReturn(0);
}

/* CQUAD4 EID PID G1 G2 G3 G4 THETA/MCID ZOFFS / - TFLAG T1 T2 T3 T4;
   CTRIA3 EID PID G1 G2 G3 THETA/MCID ZOFFS - / - TFLAG T1 T2 T3. */
static PetscErrorCode CardShell(NasReader *rd, CmsDeckElemKind kind, PetscInt nv)
{
  PetscInt eid, pid, nodes[4], zoff = 3 + nv + 1, tflag = (nv == 4) ? 10 : 10;

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, tflag + nv));
  PetscCall(FInt(rd, 1, "EID", PETSC_TRUE, 0, 1, IdMax(), &eid));
  PetscCall(FInt(rd, 2, "PID", PETSC_FALSE, eid, 1, IdMax(), &pid));
  for (PetscInt k = 0; k < nv; k++) PetscCall(FInt(rd, 3 + k, "node", PETSC_TRUE, 0, 1, IdMax(), &nodes[k]));
  /* THETA/MCID (material orientation) has no effect on isotropic MAT1, but must be a number */
  if (!FBlank(rd, 3 + nv)) {
    PetscReal  th;
    PetscInt64 mc;
    char       tok[48];
    Printable(FText(rd, 3 + nv), rd->f[3 + nv].len, tok);
    NasCheck(rd, ParseReal(FText(rd, 3 + nv), rd->f[3 + nv].len, &th) || ParseInt(FText(rd, 3 + nv), rd->f[3 + nv].len, &mc), 3 + nv, "THETA/MCID: expected a real angle or an integer system id, found '%s'", tok);
  }
  PetscCall(FZero(rd, zoff, "ZOFFS", "shell offsets are not supported"));
  for (PetscInt k = tflag; k <= tflag + nv; k++) NasCheck(rd, FBlank(rd, k), k, "TFLAG/Ti (thickness at the corners) is not supported: give the thickness on PSHELL");
  PetscCall(DeckAddElem(rd->b, eid, kind, nv == 4 ? CMS_ELEM_QUAD4 : CMS_ELEM_TRI3, pid, nv, nodes, rd->src, CardHash(rd), NULL));
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckOfft(NasReader *rd, PetscInt i, char offt[4])
{
  static const char *valid[8] = {"GGG", "BGG", "GGO", "BGO", "GOG", "BOG", "GOO", "BOO"};
  PetscBool          ok       = PETSC_FALSE;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < 8; k++)
    if (FIsWord(rd, i, valid[k])) {
      memcpy(offt, valid[k], 4);
      ok = PETSC_TRUE;
    }
  NasCheck(rd, ok, i, "OFFT must be one of GGG BGG GGO BGO GOG BOG GOO BOO");
  PetscFunctionReturn(0);
}

/* X1/G0 X2 X3 at fields i..i+2: G0 (integer) or a vector (reals). */
static PetscErrorCode Orientation(NasReader *rd, PetscInt i, PetscBool *given, PetscReal v[3], PetscInt *g0)
{
  PetscInt64 iv;

  PetscFunctionBeginUser;
  *given = PETSC_FALSE;
  *g0    = 0;
  v[0] = v[1] = v[2] = 0;
  if (FBlank(rd, i)) {
    NasCheck(rd, FBlank(rd, i + 1) && FBlank(rd, i + 2), i, "X1 is blank but X2/X3 are given");
    PetscFunctionReturn(0);
  }
  *given = PETSC_TRUE;
  if (ParseInt(FText(rd, i), rd->f[i].len, &iv)) {
    PetscCall(FInt(rd, i, "G0", PETSC_TRUE, 0, 1, IdMax(), g0));
    NasCheck(rd, FBlank(rd, i + 1) && FBlank(rd, i + 2), i + 1, "X2/X3 must be blank when field 6 is a node G0");
  } else {
    PetscCall(FReal(rd, i, "X1", PETSC_TRUE, 0, &v[0]));
    PetscCall(FReal(rd, i + 1, "X2", PETSC_FALSE, 0, &v[1]));
    PetscCall(FReal(rd, i + 2, "X3", PETSC_FALSE, 0, &v[2]));
  }
  PetscFunctionReturn(0);
}

/* CBAR EID PID GA GB X1/G0 X2 X3 OFFT / PA PB W1A W2A W3A W1B W2B W3B;
   CBEAM likewise (field 9 OFFT or BIT) / ... / SA SB. */
static PetscErrorCode CardBar(NasReader *rd, CmsDeckElemKind kind)
{
  PetscInt  beam = kind == CMS_DECK_CBEAM, eid, pid, n[2], g0, e, pa, pb;
  PetscReal v[3];
  PetscBool given;
  char      offt[4] = "GGG";

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, beam ? 18 : 16));
  PetscCall(FInt(rd, 1, "EID", PETSC_TRUE, 0, 1, IdMax(), &eid));
  PetscCall(FInt(rd, 2, "PID", PETSC_FALSE, rd->b->has_baror[beam] && rd->b->baror_pid[beam] > 0 ? rd->b->baror_pid[beam] : eid, 1, IdMax(), &pid));
  PetscCall(FInt(rd, 3, "GA", PETSC_TRUE, 0, 1, IdMax(), &n[0]));
  PetscCall(FInt(rd, 4, "GB", PETSC_TRUE, 0, 1, IdMax(), &n[1]));
  NasCheck(rd, n[0] != n[1], 4, "GA = GB = %" PetscInt_FMT, n[0]);
  PetscCall(Orientation(rd, 5, &given, v, &g0));
  if (!given) {
    NasCheck(rd, rd->b->has_baror[beam], 5, "no orientation (X1/G0 blank and no %s default)", beam ? "BEAMOR" : "BAROR");
    g0 = rd->b->baror_g0[beam];
    for (PetscInt k = 0; k < 3; k++) v[k] = rd->b->baror_v[beam][k];
    NasCheck(rd, g0 > 0 || v[0] != 0 || v[1] != 0 || v[2] != 0, 5, "no orientation (X1/G0 blank and the %s default has none)", beam ? "BEAMOR" : "BAROR");
  }
  if (!FBlank(rd, 8)) {
    PetscReal bit;
    NasCheck(rd, !(beam && ParseReal(FText(rd, 8), rd->f[8].len, &bit)), 8, "BIT (beam-p elements) is not supported");
    PetscCall(CheckOfft(rd, 8, offt));
  } else if (rd->b->has_baror[beam]) memcpy(offt, rd->b->baror_offt[beam], 4);
  NasCheck(rd, g0 <= 0 || (g0 != n[0] && g0 != n[1]), 5, "G0 = %" PetscInt_FMT " is one of the element's nodes", g0);
  PetscCall(FComp(rd, 9, "PA", PETSC_FALSE, &pa));
  PetscCall(FComp(rd, 10, "PB", PETSC_FALSE, &pb));
  NasCheck(rd, !pa && !pb, !pa ? 10 : 9, "pin flags (PA/PB releases) are not supported");
  for (PetscInt k = 11; k <= 16; k++) PetscCall(FZero(rd, k, "offset WA/WB", "beam offsets are not supported"));
  if (beam) {
    PetscInt sa, sb;
    PetscCall(FInt(rd, 17, "SA", PETSC_FALSE, 0, 0, IdMax(), &sa));
    PetscCall(FInt(rd, 18, "SB", PETSC_FALSE, 0, 0, IdMax(), &sb));
    NasCheck(rd, !sa && !sb, 17, "warping scalar points SA/SB are not supported");
  }
  PetscCall(DeckAddElem(rd->b, eid, kind, CMS_ELEM_BEAM2, pid, 2, n, rd->src, CardHash(rd), &e));
  PetscCall(DeckAddBeam(rd->b, e, v, g0, offt));
  PetscFunctionReturn(0);
}

/* BAROR - PID - - X1/G0 X2 X3 OFFT; BEAMOR the same. */
static PetscErrorCode CardBaror(NasReader *rd, PetscInt beam)
{
  PetscBool given;

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 8));
  NasCheck(rd, !rd->b->has_baror[beam], 0, "%s given twice", rd->name);
  PetscCall(FInt(rd, 2, "PID", PETSC_FALSE, 0, 1, IdMax(), &rd->b->baror_pid[beam]));
  PetscCall(Orientation(rd, 5, &given, rd->b->baror_v[beam], &rd->b->baror_g0[beam]));
  memcpy(rd->b->baror_offt[beam], "GGG", 4);
  if (!FBlank(rd, 8)) PetscCall(CheckOfft(rd, 8, rd->b->baror_offt[beam]));
  rd->b->has_baror[beam] = PETSC_TRUE;
  PetscFunctionReturn(0);
}

static void PropInit(NasReader *rd, CmsDeckProp *p, CmsDeckPropType type)
{
  PetscMemzero(p, sizeof(*p));
  p->type = type;
  p->mid = p->mid2 = p->mid3 = -1;
  p->mat = p->mat2 = p->mat3 = -1;
  p->src                     = rd->src;
  PetscStrncpy(p->card, rd->name, sizeof(p->card));
}

/* PSOLID PID MID CORDM IN STRESS ISOP FCTN */
static PetscErrorCode CardPsolid(NasReader *rd)
{
  CmsDeckProp p;

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 7));
  PropInit(rd, &p, CMS_DECK_PROP_SOLID);
  PetscCall(FInt(rd, 1, "PID", PETSC_TRUE, 0, 1, IdMax(), &p.id));
  PetscCall(FInt(rd, 2, "MID", PETSC_TRUE, 0, 1, IdMax(), &p.mid));
  PetscCall(FInt(rd, 3, "CORDM", PETSC_FALSE, 0, -1, IdMax(), &p.cordm));
  NasCheck(rd, FBlank(rd, 4), 4, "IN (integration network) is not supported: flexcms uses its own full-integration rules (docs/elements.md); leave it blank");
  NasCheck(rd, FBlank(rd, 6) || FIsWord(rd, 6, "FULL"), 6, "ISOP other than FULL (reduced or selective integration) is not supported; leave it blank");
  NasCheck(rd, FBlank(rd, 7) || FIsWord(rd, 7, "SMECH"), 7, "FCTN other than SMECH (fluid elements) is not supported");
  PetscCall(DeckAddProp(rd->b, &p, CardHash(rd)));
  PetscFunctionReturn(0);
}

/* PSHELL PID MID1 T MID2 12I/T^3 MID3 TS/T NSM / Z1 Z2 MID4 */
static PetscErrorCode CardPshell(NasReader *rd)
{
  CmsDeckProp p;
  PetscInt    mid4;

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 11));
  PropInit(rd, &p, CMS_DECK_PROP_SHELL);
  PetscCall(FInt(rd, 1, "PID", PETSC_TRUE, 0, 1, IdMax(), &p.id));
  PetscCall(FInt(rd, 2, "MID1", PETSC_FALSE, -1, 1, IdMax(), &p.mid));
  PetscCall(FReal(rd, 3, "T", PETSC_TRUE, 0, &p.t));
  NasCheck(rd, p.t > 0, 3, "thickness T = %g must be positive", (double)p.t);
  PetscCall(FInt(rd, 4, "MID2", PETSC_FALSE, -1, 1, IdMax(), &p.mid2));
  PetscCall(FReal(rd, 5, "12I/T^3", PETSC_FALSE, 1.0, &p.bend_ratio));
  NasCheck(rd, p.bend_ratio >= 0, 5, "12I/T^3 = %g must not be negative", (double)p.bend_ratio);
  PetscCall(FInt(rd, 6, "MID3", PETSC_FALSE, -1, 1, IdMax(), &p.mid3));
  PetscCall(FReal(rd, 7, "TS/T", PETSC_FALSE, 0.833333, &p.ts_t));
  NasCheck(rd, p.ts_t >= 0, 7, "TS/T = %g must not be negative", (double)p.ts_t);
  PetscCall(FReal(rd, 8, "NSM", PETSC_FALSE, 0.0, &p.nsm));
  /* Z1, Z2: stress recovery only */
  PetscCall(FInt(rd, 11, "MID4", PETSC_FALSE, 0, 1, IdMax(), &mid4));
  NasCheck(rd, !mid4, 11, "MID4 (membrane-bending coupling) is not supported");
  NasCheck(rd, p.mid > 0 || p.mid2 > 0, 2, "neither MID1 nor MID2 is given");
  PetscCall(DeckAddProp(rd->b, &p, CardHash(rd)));
  PetscFunctionReturn(0);
}

/* PBAR PID MID A I1 I2 J NSM - / C1 C2 D1 D2 E1 E2 F1 F2 / K1 K2 I12 */
static PetscErrorCode CardPbar(NasReader *rd)
{
  CmsDeckProp p;

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 19));
  PropInit(rd, &p, CMS_DECK_PROP_BEAM);
  PetscCall(FInt(rd, 1, "PID", PETSC_TRUE, 0, 1, IdMax(), &p.id));
  PetscCall(FInt(rd, 2, "MID", PETSC_TRUE, 0, 1, IdMax(), &p.mid));
  PetscCall(FReal(rd, 3, "A", PETSC_FALSE, 0, &p.A));
  PetscCall(FReal(rd, 4, "I1", PETSC_FALSE, 0, &p.I1));
  PetscCall(FReal(rd, 5, "I2", PETSC_FALSE, 0, &p.I2));
  PetscCall(FReal(rd, 6, "J", PETSC_FALSE, 0, &p.J));
  PetscCall(FReal(rd, 7, "NSM", PETSC_FALSE, 0, &p.nsm));
  for (PetscInt k = 9; k <= 16; k++) {
    PetscReal c;
    PetscCall(FReal(rd, k, "stress recovery point", PETSC_FALSE, 0, &c));
  }
  /* blank K1/K2: shear flexibility neglected (Nastran) */
  PetscCall(FReal(rd, 17, "K1", PETSC_FALSE, 0, &p.K1));
  PetscCall(FReal(rd, 18, "K2", PETSC_FALSE, 0, &p.K2));
  PetscCall(FReal(rd, 19, "I12", PETSC_FALSE, 0, &p.I12));
  NasCheck(rd, p.I12 == 0, 19, "I12 = %g: unsymmetric sections (non-zero product of inertia) are not supported; give I1, I2 in the principal axes", (double)p.I12);
  NasCheck(rd, p.A > 0 && p.I1 > 0 && p.I2 > 0 && p.J > 0, 3, "A, I1, I2 and J must be positive (A %g, I1 %g, I2 %g, J %g)", (double)p.A, (double)p.I1, (double)p.I2, (double)p.J);
  NasCheck(rd, p.K1 >= 0 && p.K2 >= 0, 17, "K1, K2 must not be negative");
  PetscCall(DeckAddProp(rd->b, &p, CardHash(rd)));
  PetscFunctionReturn(0);
}

/* PBEAM PID MID A I1 I2 I12 J NSM / C1 .. F2 (end A) / [SO X/XB A I1 I2 I12 J NSM [/ C1 .. F2 when SO = YES]]...
   / K1 K2 S1 S2 NSI(A) NSI(B) CW(A) CW(B) / M1(A) M2(A) M1(B) M2(B) N1(A) N2(A) N1(B) N2(B).
   Only constant sections: every station's (A, I1, I2, I12, J, NSM) equals end A or is blank. */
static PetscErrorCode CardPbeam(NasReader *rd)
{
  CmsDeckProp p;
  PetscReal   a[6], tail[16];
  PetscInt    i = 17;

  PetscFunctionBeginUser;
  PropInit(rd, &p, CMS_DECK_PROP_BEAM);
  PetscCall(FInt(rd, 1, "PID", PETSC_TRUE, 0, 1, IdMax(), &p.id));
  PetscCall(FInt(rd, 2, "MID", PETSC_TRUE, 0, 1, IdMax(), &p.mid));
  {
    static const char *nm[6] = {"A", "I1", "I2", "I12", "J", "NSM"};
    for (PetscInt k = 0; k < 6; k++) PetscCall(FReal(rd, 3 + k, nm[k], PETSC_FALSE, 0, &a[k]));
  }
  /* end A's stress points C1..F2 unless field 9 already starts a station */
  if (FIsWord(rd, 9, "YES") || FIsWord(rd, 9, "YESA") || FIsWord(rd, 9, "NO")) i = 9;
  else
    for (PetscInt k = 9; k <= 16; k++) {
      PetscReal c;
      PetscCall(FReal(rd, k, "stress recovery point", PETSC_FALSE, 0, &c));
    }
  while (i < rd->nf && !FBlank(rd, i) && (FIsWord(rd, i, "YES") || FIsWord(rd, i, "YESA") || FIsWord(rd, i, "NO"))) {
    PetscReal xxb;
    PetscCall(FReal(rd, i + 1, "X/XB", PETSC_TRUE, 0, &xxb));
    for (PetscInt k = 0; k < 6; k++) {
      PetscReal s;
      if (FBlank(rd, i + 2 + k)) continue;
      PetscCall(FReal(rd, i + 2 + k, "station section value", PETSC_TRUE, 0, &s));
      NasCheck(rd, s == a[k], i + 2 + k, "tapered beams are not supported (the section at X/XB = %g differs from end A)", (double)xxb);
    }
    /* SO = YES: the station's own stress points follow; YESA, NO: none */
    if (FIsWord(rd, i, "YES")) {
      for (PetscInt k = 8; k < 16; k++) {
        PetscReal c;
        PetscCall(FReal(rd, i + k, "stress recovery point", PETSC_FALSE, 0, &c));
      }
      i += 16;
    } else i += 8;
  }
  PetscCall(FMax(rd, i + 15));
  for (PetscInt k = 0; k < 16; k++) {
    static const char *nm[16] = {"K1", "K2", "S1", "S2", "NSI(A)", "NSI(B)", "CW(A)", "CW(B)", "M1(A)", "M2(A)", "M1(B)", "M2(B)", "N1(A)", "N2(A)", "N1(B)", "N2(B)"};
    PetscCall(FReal(rd, i + k, nm[k], PETSC_FALSE, k < 2 ? 1.0 : 0.0, &tail[k]));
    if (k >= 4) NasCheck(rd, tail[k] == 0, i + k, "%s = %g is not supported (non-structural inertia, warping and offsets of the mass and neutral axes)", nm[k], (double)tail[k]);
  }
  /* S1, S2 (shear relief) only matter for tapered sections */
  p.A   = a[0];
  p.I1  = a[1];
  p.I2  = a[2];
  p.I12 = a[3];
  p.J   = a[4];
  p.nsm = a[5];
  p.K1  = tail[0];
  p.K2  = tail[1];
  NasCheck(rd, p.I12 == 0, 6, "I12 = %g: unsymmetric sections (non-zero product of inertia) are not supported; give I1, I2 in the principal axes", (double)p.I12);
  NasCheck(rd, p.A > 0 && p.I1 > 0 && p.I2 > 0 && p.J > 0, 3, "A, I1, I2 and J must be positive (A %g, I1 %g, I2 %g, J %g)", (double)p.A, (double)p.I1, (double)p.I2, (double)p.J);
  NasCheck(rd, p.K1 >= 0 && p.K2 >= 0, i, "K1, K2 must not be negative");
  PetscCall(DeckAddProp(rd->b, &p, CardHash(rd)));
  PetscFunctionReturn(0);
}

/* MAT1 MID E G NU RHO A TREF GE / ST SC SS MCSID */
static PetscErrorCode CardMat1(NasReader *rd)
{
  CmsDeckMat m;
  PetscBool  hE, hG, hN;
  PetscInt   mcsid;

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 12));
  PetscCall(PetscMemzero(&m, sizeof(m)));
  m.src = rd->src;
  PetscCall(FInt(rd, 1, "MID", PETSC_TRUE, 0, 1, IdMax(), &m.id));
  hE = (PetscBool)!FBlank(rd, 2);
  hG = (PetscBool)!FBlank(rd, 3);
  hN = (PetscBool)!FBlank(rd, 4);
  PetscCall(FReal(rd, 2, "E", PETSC_FALSE, 0, &m.E));
  PetscCall(FReal(rd, 3, "G", PETSC_FALSE, 0, &m.G));
  PetscCall(FReal(rd, 4, "NU", PETSC_FALSE, 0, &m.nu));
  PetscCall(FReal(rd, 5, "RHO", PETSC_FALSE, 0, &m.rho));
  for (PetscInt k = 6; k <= 11; k++) {
    PetscReal x;
    PetscCall(FReal(rd, k, "A/TREF/GE/ST/SC/SS", PETSC_FALSE, 0, &x));
  }
  PetscCall(FInt(rd, 12, "MCSID", PETSC_FALSE, 0, 0, IdMax(), &mcsid));
  NasCheck(rd, hE || hG, 2, "E and G may not both be blank");
  NasCheck(rd, !hE || m.E >= 0, 2, "E = %g must not be negative", (double)m.E);
  NasCheck(rd, !hG || m.G >= 0, 3, "G = %g must not be negative", (double)m.G);
  NasCheck(rd, !hN || (m.nu > -1.0 && m.nu <= 0.5), 4, "NU = %g must lie in (-1, 0.5]", (double)m.nu);
  m.given = (hE ? 1 : 0) | (hG ? 2 : 0) | (hN ? 4 : 0);
  /* Nastran's MAT1 rules for the blank ones */
  if (hE && hG && !hN) m.nu = m.G > 0 ? m.E / (2 * m.G) - 1 : 0;
  else if (hE && !hG && hN) m.G = m.E / (2 * (1 + m.nu));
  else if (!hE && hG && hN) m.E = 2 * (1 + m.nu) * m.G;
  else if (hE && !hG && !hN) m.G = m.nu = 0;
  else if (!hE && hG && !hN) m.E = m.nu = 0;
  NasCheck(rd, !(hE && hG && !hN) || (m.nu > -1 && m.nu <= 0.5), 3, "NU = E/(2G) - 1 = %g from E and G is outside (-1, 0.5]", (double)m.nu);
  m.consistent = (PetscBool)(m.G > 0 && (1 + m.nu) > 0 && PetscAbsReal(1 - m.E / (2 * (1 + m.nu) * m.G)) <= 0.01);
  PetscCall(DeckAddMat(rd->b, &m, CardHash(rd)));
  PetscFunctionReturn(0);
}

/* CONM2 EID G CID M X1 X2 X3 - / I11 I21 I22 I31 I32 I33 */
static PetscErrorCode CardConm2(NasReader *rd)
{
  CmsDeckMass m;

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 14));
  PetscCall(PetscMemzero(&m, sizeof(m)));
  m.src = rd->src;
  PetscCall(FInt(rd, 1, "EID", PETSC_TRUE, 0, 1, IdMax(), &m.id));
  PetscCall(FInt(rd, 2, "G", PETSC_TRUE, 0, 1, IdMax(), &m.node));
  PetscCall(FInt(rd, 3, "CID", PETSC_FALSE, 0, -1, IdMax(), &m.cid));
  PetscCall(FReal(rd, 4, "M", PETSC_TRUE, 0, &m.m));
  NasCheck(rd, m.m >= 0, 4, "mass M = %g is negative", (double)m.m);
  for (PetscInt k = 0; k < 3; k++) PetscCall(FReal(rd, 5 + k, "offset X", PETSC_FALSE, 0, &m.x_card[k]));
  for (PetscInt k = 0; k < 6; k++) PetscCall(FReal(rd, 9 + k, "inertia Iij", PETSC_FALSE, 0, &m.i_card[k]));
  NasCheck(rd, m.i_card[0] >= 0 && m.i_card[2] >= 0 && m.i_card[5] >= 0, 9, "moments of inertia I11, I22, I33 must not be negative");
  PetscCall(DeckAddMass(rd->b, &m, CardHash(rd)));
  PetscFunctionReturn(0);
}

/* A copy of n entries of a scratch list in its own allocation. */
static PetscErrorCode CopyList(size_t size, PetscInt n, const void *src, void **dst)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMalloc(size * (size_t)PetscMax(n, 1), dst));
  if (n) PetscCall(PetscMemcpy(*dst, src, size * (size_t)n));
  PetscFunctionReturn(0);
}

/* RBE2 EID GN CM GM1 GM2 ... (THRU ranges) [ALPHA [TREF]] */
static PetscErrorCode CardRbe2(NasReader *rd)
{
  CmsDeckRbe2 r;
  PetscInt    last = rd->nf - 1;
  PetscReal   x;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&r, sizeof(r)));
  r.src = rd->src;
  PetscCall(FInt(rd, 1, "EID", PETSC_TRUE, 0, 1, IdMax(), &r.id));
  PetscCall(FInt(rd, 2, "GN", PETSC_TRUE, 0, 1, IdMax(), &r.gn));
  PetscCall(FComp(rd, 3, "CM", PETSC_TRUE, &r.cm));
  while (last > 3 && FBlank(rd, last)) last--;
  /* trailing reals: ALPHA (thermal expansion) and TREF, no effect on K or M */
  for (PetscInt k = 0; k < 2 && last > 3 && ParseReal(FText(rd, last), rd->f[last].len, &x); k++) {
    last--;
    while (last > 3 && FBlank(rd, last)) last--;
  }
  rd->ntmp = 0;
  PetscCall(IdList(rd, 4, last, "dependent node GM", &rd->tmp_i, &rd->ntmp, &rd->cap_tmp_i));
  NasCheck(rd, rd->ntmp > 0, 4, "no dependent nodes GM");
  r.ndep = rd->ntmp;
  PetscCall(CopyList(sizeof(PetscInt), r.ndep, rd->tmp_i, (void **)&r.dep));
  PetscCall(DeckAddRbe2(rd->b, &r, CardHash(rd)));
  PetscFunctionReturn(0);
}

/* RBE3 EID - REFGRID REFC WT1 C1 G1,1 G1,2 ... WT2 C2 G2,1 ... [UM ...] [ALPHA a] */
static PetscErrorCode CardRbe3(NasReader *rd)
{
  CmsDeckRbe3 r;
  PetscInt    i = 5, last = rd->nf - 1, n = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&r, sizeof(r)));
  r.src = rd->src;
  PetscCall(FInt(rd, 1, "EID", PETSC_TRUE, 0, 1, IdMax(), &r.id));
  NasCheck(rd, FBlank(rd, 2), 2, "field 3 must be blank");
  PetscCall(FInt(rd, 3, "REFGRID", PETSC_TRUE, 0, 1, IdMax(), &r.ref));
  PetscCall(FComp(rd, 4, "REFC", PETSC_TRUE, &r.refc));
  while (last >= i && FBlank(rd, last)) last--;
  rd->ntmp = 0;
  while (i <= last) {
    PetscReal wt, tmp;
    PetscInt  comp, n0 = rd->ntmp, j;
    char      tok[48];
    if (FBlank(rd, i)) {
      i++;
      continue;
    }
    NasCheck(rd, !FIsWord(rd, i, "UM"), i, "UM (user-chosen dependent DOFs) is not supported");
    if (FIsWord(rd, i, "ALPHA")) { /* thermal expansion: no effect on K or M */
      i += 2;
      continue;
    }
    Printable(FText(rd, i), rd->f[i].len, tok);
    NasCheck(rd, ParseReal(FText(rd, i), rd->f[i].len, &wt), i, "expected a weight WTi (a real), found '%s'", tok);
    NasCheck(rd, wt >= 0, i, "weight %g is negative", (double)wt);
    PetscCall(FComp(rd, i + 1, "component Ci", PETSC_TRUE, &comp));
    i += 2;
    for (j = i; j <= last && !(FIsWord(rd, j, "UM") || FIsWord(rd, j, "ALPHA") || (!FBlank(rd, j) && ParseReal(FText(rd, j), rd->f[j].len, &tmp))); j++) { }
    PetscCall(IdList(rd, i, j - 1, "node Gij", &rd->tmp_i, &rd->ntmp, &rd->cap_tmp_i));
    NasCheck(rd, rd->ntmp > n0, i - 2, "weight group without nodes");
    PetscCall(DeckGrow(sizeof(PetscReal), rd->ntmp, &rd->cap_tmp_r, (void **)&rd->tmp_r));
    PetscCall(DeckGrow(sizeof(PetscInt), rd->ntmp, &rd->cap_tmp_c, (void **)&rd->tmp_c));
    for (PetscInt k = n0; k < rd->ntmp; k++) {
      rd->tmp_r[k] = wt;
      rd->tmp_c[k] = comp;
    }
    i = j;
  }
  n = rd->ntmp;
  NasCheck(rd, n > 0, 5, "no weighted nodes");
  r.n = n;
  PetscCall(CopyList(sizeof(PetscInt), n, rd->tmp_i, (void **)&r.nodes));
  PetscCall(CopyList(sizeof(PetscReal), n, rd->tmp_r, (void **)&r.w));
  PetscCall(CopyList(sizeof(PetscInt), n, rd->tmp_c, (void **)&r.comp));
  PetscCall(DeckAddRbe3(rd->b, &r, CardHash(rd)));
  PetscFunctionReturn(0);
}

/* SPC SID G1 C1 D1 G2 C2 D2 */
static PetscErrorCode CardSpc(NasReader *rd)
{
  PetscInt sid;

  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 7));
  PetscCall(FInt(rd, 1, "SID", PETSC_TRUE, 0, 1, IdMax(), &sid));
  for (PetscInt k = 0; k < 2; k++) {
    PetscInt g, c;
    if (k && FBlank(rd, 5) && FBlank(rd, 6) && FBlank(rd, 7)) break;
    PetscCall(FInt(rd, 2 + 3 * k, "G", PETSC_TRUE, 0, 1, IdMax(), &g));
    PetscCall(FComp(rd, 3 + 3 * k, "C", PETSC_TRUE, &c));
    PetscCall(FZero(rd, 4 + 3 * k, "D", "enforced displacements are not supported (supports only)"));
    PetscCall(DeckAddSpc(rd->b, sid, 0, g, c, rd->src));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode AddRange(NasReader *rd, PetscInt kind, PetscInt sid, PetscInt mask, PetscInt lo, PetscInt hi)
{
  PetscFunctionBeginUser;
  PetscCall(DeckGrow(sizeof(NasRange), rd->nranges + 1, &rd->cap_ranges, (void **)&rd->ranges));
  rd->ranges[rd->nranges].kind = kind;
  rd->ranges[rd->nranges].sid  = sid;
  rd->ranges[rd->nranges].mask = mask;
  rd->ranges[rd->nranges].lo   = lo;
  rd->ranges[rd->nranges].hi   = hi;
  rd->ranges[rd->nranges].src  = rd->src;
  rd->nranges++;
  PetscFunctionReturn(0);
}

/* A node list with THRU: plain ids are added (and must exist), ranges are kept for later. */
static PetscErrorCode ListCard(NasReader *rd, PetscInt kind, PetscInt sid, PetscInt mask, PetscInt first, PetscInt set)
{
  PetscFunctionBeginUser;
  rd->ntmp = 0;
  PetscCall(IdList(rd, first, rd->nf - 1, "node", &rd->tmp_i, &rd->ntmp, &rd->cap_tmp_i));
  NasCheck(rd, rd->ntmp > 0, first, "no nodes listed");
  for (PetscInt i = 0; i < rd->ntmp; i++) {
    const PetscInt *list = rd->tmp_i;
    if (list[i] == NAS_RANGE_MARK) {
      PetscCall(AddRange(rd, kind, sid, mask, list[i + 1], list[i + 2]));
      i += 2;
    } else if (kind == 0) PetscCall(DeckAddSpc(rd->b, sid, 0, list[i], mask, rd->src));
    else if (kind == 1) PetscCall(DeckAddAset(rd->b, list[i], mask, rd->src));
    else PetscCall(DeckBSetAdd(rd->b, set, PETSC_FALSE, list[i]));
  }
  PetscFunctionReturn(0);
}

/* SPC1 SID C G1 G2 ... (THRU) */
static PetscErrorCode CardSpc1(NasReader *rd)
{
  PetscInt sid, c;

  PetscFunctionBeginUser;
  PetscCall(FInt(rd, 1, "SID", PETSC_TRUE, 0, 1, IdMax(), &sid));
  PetscCall(FComp(rd, 2, "C", PETSC_TRUE, &c));
  PetscCall(ListCard(rd, 0, sid, c, 3, -1));
  PetscFunctionReturn(0);
}

/* SPCADD SID S1 S2 ... */
static PetscErrorCode CardSpcadd(NasReader *rd)
{
  PetscInt     sid;
  DeckBuilder *b = rd->b;

  PetscFunctionBeginUser;
  PetscCall(FInt(rd, 1, "SID", PETSC_TRUE, 0, 1, IdMax(), &sid));
  rd->ntmp = 0;
  PetscCall(IdList(rd, 2, rd->nf - 1, "SPC set id", &rd->tmp_i, &rd->ntmp, &rd->cap_tmp_i));
  NasCheck(rd, rd->ntmp > 0, 2, "no SPC sets listed");
  for (PetscInt i = 0; i < rd->ntmp; i++) {
    PetscInt c = b->cap_spcadd;
    NasCheck(rd, rd->tmp_i[i] != NAS_RANGE_MARK, 0, "THRU is not allowed on SPCADD");
    NasCheck(rd, rd->tmp_i[i] != sid, 0, "SPCADD %" PetscInt_FMT " lists itself", sid);
    PetscCall(DeckGrow(2 * sizeof(PetscInt), b->nspcadd + 1, &c, (void **)&b->spcadd));
    c = b->cap_spcadd;
    PetscCall(DeckGrow(sizeof(CmsDeckSource), b->nspcadd + 1, &c, (void **)&b->spcadd_src));
    b->cap_spcadd                 = c;
    b->spcadd[2 * b->nspcadd]     = sid;
    b->spcadd[2 * b->nspcadd + 1] = rd->tmp_i[i];
    b->spcadd_src[b->nspcadd++]   = rd->src;
  }
  PetscFunctionReturn(0);
}

/* ASET ID1 C1 ID2 C2 ID3 C3 ID4 C4 */
static PetscErrorCode CardAset(NasReader *rd)
{
  PetscFunctionBeginUser;
  PetscCall(FMax(rd, 8));
  for (PetscInt k = 0; k < 4; k++) {
    PetscInt g, c;
    if (k && FBlank(rd, 1 + 2 * k) && FBlank(rd, 2 + 2 * k)) continue;
    PetscCall(FInt(rd, 1 + 2 * k, "ID", PETSC_TRUE, 0, 1, IdMax(), &g));
    PetscCall(FComp(rd, 2 + 2 * k, "C", PETSC_TRUE, &c));
    PetscCall(DeckAddAset(rd->b, g, c, rd->src));
  }
  PetscFunctionReturn(0);
}

/* ASET1 C G1 G2 ... (THRU) */
static PetscErrorCode CardAset1(NasReader *rd)
{
  PetscInt c;

  PetscFunctionBeginUser;
  PetscCall(FComp(rd, 1, "C", PETSC_TRUE, &c));
  PetscCall(ListCard(rd, 1, 0, c, 2, -1));
  PetscFunctionReturn(0);
}

/* SET1 SID G1 G2 ... (THRU): the set "set1:<SID>" of nodes */
static PetscErrorCode CardSet1(NasReader *rd)
{
  PetscInt sid, set;
  char     name[CMS_NAME_LEN];

  PetscFunctionBeginUser;
  PetscCall(FInt(rd, 1, "SID", PETSC_TRUE, 0, 1, IdMax(), &sid));
  snprintf(name, sizeof(name), "set1:%" PetscInt_FMT, sid);
  PetscCall(DeckGetBSet(rd->b, name, rd->src, PETSC_FALSE, &set));
  NasCheck(rd, set < 0, 1, "SET1 %" PetscInt_FMT " defined twice", sid);
  PetscCall(DeckGetBSet(rd->b, name, rd->src, PETSC_TRUE, &set));
  /* SET1 "SKIN" lists are not node lists */
  NasCheck(rd, !FIsWord(rd, 2, "SKIN"), 2, "SET1 with SKIN is not supported");
  PetscCall(ListCard(rd, 2, sid, 0, 2, set));
  PetscFunctionReturn(0);
}

/* PARAM NAME V1 V2: COUPMASS and WTMASS are recorded, every PARAM is counted. */
static PetscErrorCode CardParam(NasReader *rd)
{
  char name[40] = "PARAM,", pn[9];
  PetscInt n;

  PetscFunctionBeginUser;
  NasCheck(rd, !FBlank(rd, 1), 1, "no parameter name");
  n = PetscMin(rd->f[1].len, 8);
  for (PetscInt k = 0; k < n; k++) pn[k] = (char)toupper((unsigned char)FText(rd, 1)[k]);
  pn[n] = 0;
  if (!strcmp(pn, "COUPMASS")) {
    PetscCall(FInt(rd, 2, "COUPMASS value", PETSC_TRUE, 0, PETSC_MIN_INT / 2, PETSC_MAX_INT / 2, &rd->d->coupmass));
  } else if (!strcmp(pn, "WTMASS")) {
    PetscCall(FReal(rd, 2, "WTMASS value", PETSC_TRUE, 1.0, &rd->d->wtmass));
    NasCheck(rd, rd->d->wtmass > 0, 2, "WTMASS = %g must be positive", (double)rd->d->wtmass);
    rd->d->has_wtmass = PETSC_TRUE;
  }
  PetscCall(PetscStrlcat(name, pn, sizeof(name)));
  PetscCall(DeckSkip(rd->b, name, rd->src));
  PetscFunctionReturn(0);
}

/* Cards that do not change K or M (analysis control, loads, design, output): skipped, counted. */
static const char *const skip_cards[] = {"EIGRL", "EIGR", "EIGB", "EIGC", "EIGP", "DTI", "DOPTPRM", "DESVAR", "DRESP1", "DRESP2", "DRESP3", "DCONSTR", "DCONADD", "DVPREL1", "DVPREL2", "DVCREL1", "DVMREL1", "DLINK", "DEQATN", "DTABLE", "TABLED1", "TABLED2", "TABLED3", "TABLED4", "TABLEM1", "TABLEM2", "TABLEM3", "TABLEM4", "TABDMP1", "TABLES1", "FORCE", "FORCE1", "FORCE2", "MOMENT", "MOMENT1", "MOMENT2", "PLOAD", "PLOAD1", "PLOAD2", "PLOAD4", "GRAV", "ACCEL", "ACCEL1", "RFORCE", "LOAD", "SLOAD", "SPCD", "DEFORM", "TEMP", "TEMPD", "TEMPP1", "FREQ", "FREQ1", "FREQ2", "FREQ3", "FREQ4", "FREQ5", "TSTEP", "NLPARM", "NLPCI", "RLOAD1", "RLOAD2", "TLOAD1", "TLOAD2", "DLOAD", "DAREA", "DPHASE", "DELAY", "MONPNT1", "MDLPRM", "PLOTEL", "SUPORT", "SUPORT1", "MAT4", "MAT5", "MATT1", "MATS1", "MAT4", "USET", "USET1", "TABRND1", "RANDPS", "ENDDATA", NULL};

/* Cards flexcms refuses (they change K, M or the DOF sets, and are not supported), with why. */
typedef struct {
  const char *name, *why;
} NasRefused;
static const NasRefused refused_cards[] = {
  {"CQUAD8",  "8-node shells are not in flexcms' element library"},
  {"CTRIA6",  "6-node shells are not in flexcms' element library"},
  {"CQUADR",  "only CQUAD4 and CTRIA3 shells are supported"},
  {"CTRIAR",  "only CQUAD4 and CTRIA3 shells are supported"},
  {"CQUAD",   "only CQUAD4 and CTRIA3 shells are supported"},
  {"CSHEAR",  "shear panels are not supported"},
  {"CROD",    "rod elements are not supported (use CBAR)"},
  {"CONROD",  "rod elements are not supported (use CBAR)"},
  {"CTUBE",   "rod elements are not supported (use CBAR)"},
  {"CPYRAM",  "pyramids are not in flexcms' element library"},
  {"CBEND",   "curved beams are not supported"},
  {"CELAS1",  "scalar springs are not supported"},
  {"CELAS2",  "scalar springs are not supported"},
  {"CELAS3",  "scalar springs are not supported"},
  {"CELAS4",  "scalar springs are not supported"},
  {"CDAMP1",  "dampers are not supported"},
  {"CDAMP2",  "dampers are not supported"},
  {"CVISC",   "dampers are not supported"},
  {"CBUSH",   "bushings are not supported"},
  {"CBUSH1D", "bushings are not supported"},
  {"CGAP",    "gap elements are not supported"},
  {"CWELD",   "connectors are not supported"},
  {"CFAST",   "connectors are not supported"},
  {"CSEAM",   "connectors are not supported"},
  {"CMASS1",  "scalar masses are not supported (use CONM2)"},
  {"CMASS2",  "scalar masses are not supported (use CONM2)"},
  {"CMASS3",  "scalar masses are not supported (use CONM2)"},
  {"CMASS4",  "scalar masses are not supported (use CONM2)"},
  {"CONM1",   "6x6 mass matrices are not supported (use CONM2)"},
  {"GENEL",   "general elements are not supported"},
  {"CTRIAX6", "axisymmetric elements are not supported"},
  {"PCOMP",   "composite shells are not supported"},
  {"PCOMPG",  "composite shells are not supported"},
  {"PCOMPS",  "composite solids are not supported"},
  {"PROD",    "rod properties are not supported"},
  {"PTUBE",   "rod properties are not supported"},
  {"PELAS",   "scalar springs are not supported"},
  {"PDAMP",   "dampers are not supported"},
  {"PBUSH",   "bushings are not supported"},
  {"PGAP",    "gap elements are not supported"},
  {"PSHEAR",  "shear panels are not supported"},
  {"PBARL",   "cross-section libraries are not supported: give A, I1, I2, J on PBAR"},
  {"PBEAML",  "cross-section libraries are not supported: give A, I1, I2, J on PBEAM"},
  {"PLSOLID", "hyperelastic solids are not supported"},
  {"PMASS",   "scalar masses are not supported"},
  {"MAT2",    "only isotropic MAT1 materials are supported"},
  {"MAT3",    "only isotropic MAT1 materials are supported"},
  {"MAT8",    "only isotropic MAT1 materials are supported"},
  {"MAT9",    "only isotropic MAT1 materials are supported"},
  {"MAT10",   "only isotropic MAT1 materials are supported"},
  {"MAT11",   "only isotropic MAT1 materials are supported"},
  {"MATHP",   "only isotropic MAT1 materials are supported"},
  {"MATHE",   "only isotropic MAT1 materials are supported"},
  {"MPC",     "multipoint constraints are not supported"},
  {"MPCADD",  "multipoint constraints are not supported"},
  {"RBAR",    "only RBE2 and RBE3 rigid elements are supported"},
  {"RBAR1",   "only RBE2 and RBE3 rigid elements are supported"},
  {"RBE1",    "only RBE2 and RBE3 rigid elements are supported"},
  {"RROD",    "only RBE2 and RBE3 rigid elements are supported"},
  {"RSPLINE", "only RBE2 and RBE3 rigid elements are supported"},
  {"RTRPLT",  "only RBE2 and RBE3 rigid elements are supported"},
  {"RJOINT",  "only RBE2 and RBE3 rigid elements are supported"},
  {"RSSCON",  "only RBE2 and RBE3 rigid elements are supported"},
  {"GMSPC",   "only SPC and SPC1 supports are supported"},
  {"SPCAX",   "only SPC and SPC1 supports are supported"},
  {"DMIG",    "direct matrix input is not supported"},
  {"DMI",     "direct matrix input is not supported"},
  {"SPOINT",  "scalar points are not supported"},
  {"EPOINT",  "extra points are not supported"},
  {"QSET",    "generalized coordinates (QSET) are not supported: flexcms computes the modes itself"},
  {"QSET1",   "generalized coordinates (QSET) are not supported: flexcms computes the modes itself"},
  {"BSET",    "BSET/CSET are not supported: give the boundary with ASET/ASET1"},
  {"BSET1",   "BSET/CSET are not supported: give the boundary with ASET/ASET1"},
  {"CSET",    "BSET/CSET are not supported: give the boundary with ASET/ASET1"},
  {"CSET1",   "BSET/CSET are not supported: give the boundary with ASET/ASET1"},
  {"OMIT",    "OMIT changes the analysis set and is not supported"},
  {"OMIT1",   "OMIT changes the analysis set and is not supported"},
  {"SESET",   "superelements are not supported"},
  {"SEELT",   "superelements are not supported"},
  {"CORD1R",  "unsupported coordinate system: only CORD2R, CORD2C and CORD2S are supported"},
  {"CORD1C",  "unsupported coordinate system: only CORD2R, CORD2C and CORD2S are supported"},
  {"CORD1S",  "unsupported coordinate system: only CORD2R, CORD2C and CORD2S are supported"},
  {"CORD3G",  "unsupported coordinate system: only CORD2R, CORD2C and CORD2S are supported"},
  {"CORD3R",  "unsupported coordinate system: only CORD2R, CORD2C and CORD2S are supported"},
  {NULL,      NULL                                                                           }
};

static PetscErrorCode DispatchCard(NasReader *rd)
{
  const char *n = rd->name;

  PetscFunctionBeginUser;
  if (!strcmp(n, "GRID")) PetscCall(CardGrid(rd));
  else if (!strcmp(n, "CTETRA")) PetscCall(CardSolid(rd, CMS_DECK_CTETRA, 4, 6, CMS_ELEM_TET4, CMS_ELEM_TET10));
  else if (!strcmp(n, "CHEXA")) PetscCall(CardSolid(rd, CMS_DECK_CHEXA, 8, 12, CMS_ELEM_HEX8, CMS_ELEM_HEX20));
  else if (!strcmp(n, "CPENTA")) PetscCall(CardSolid(rd, CMS_DECK_CPENTA, 6, 9, CMS_ELEM_WEDGE6, CMS_ELEM_WEDGE6));
  else if (!strcmp(n, "CQUAD4")) PetscCall(CardShell(rd, CMS_DECK_CQUAD4, 4));
  else if (!strcmp(n, "CTRIA3")) PetscCall(CardShell(rd, CMS_DECK_CTRIA3, 3));
  else if (!strcmp(n, "CBAR")) PetscCall(CardBar(rd, CMS_DECK_CBAR));
  else if (!strcmp(n, "CBEAM")) PetscCall(CardBar(rd, CMS_DECK_CBEAM));
  else if (!strcmp(n, "BAROR")) PetscCall(CardBaror(rd, 0));
  else if (!strcmp(n, "BEAMOR")) PetscCall(CardBaror(rd, 1));
  else if (!strcmp(n, "CORD2R")) PetscCall(CardCord2(rd, CMS_DECK_COORD_RECT));
  else if (!strcmp(n, "CORD2C")) PetscCall(CardCord2(rd, CMS_DECK_COORD_CYL));
  else if (!strcmp(n, "CORD2S")) PetscCall(CardCord2(rd, CMS_DECK_COORD_SPH));
  else if (!strcmp(n, "GRDSET")) PetscCall(CardGrdset(rd));
  else if (!strcmp(n, "PSOLID")) PetscCall(CardPsolid(rd));
  else if (!strcmp(n, "PSHELL")) PetscCall(CardPshell(rd));
  else if (!strcmp(n, "PBAR")) PetscCall(CardPbar(rd));
  else if (!strcmp(n, "PBEAM")) PetscCall(CardPbeam(rd));
  else if (!strcmp(n, "MAT1")) PetscCall(CardMat1(rd));
  else if (!strcmp(n, "CONM2")) PetscCall(CardConm2(rd));
  else if (!strcmp(n, "RBE2")) PetscCall(CardRbe2(rd));
  else if (!strcmp(n, "RBE3")) PetscCall(CardRbe3(rd));
  else if (!strcmp(n, "SPC")) PetscCall(CardSpc(rd));
  else if (!strcmp(n, "SPC1")) PetscCall(CardSpc1(rd));
  else if (!strcmp(n, "SPCADD")) PetscCall(CardSpcadd(rd));
  else if (!strcmp(n, "ASET")) PetscCall(CardAset(rd));
  else if (!strcmp(n, "ASET1")) PetscCall(CardAset1(rd));
  else if (!strcmp(n, "SET1")) PetscCall(CardSet1(rd));
  else if (!strcmp(n, "PARAM")) PetscCall(CardParam(rd));
  else {
    for (PetscInt k = 0; skip_cards[k]; k++)
      if (!strcmp(n, skip_cards[k])) {
        PetscCall(DeckSkip(rd->b, n, rd->src));
        PetscFunctionReturn(0);
      }
    for (PetscInt k = 0; refused_cards[k].name; k++) NasCheck(rd, strcmp(n, refused_cards[k].name), 0, "%s is not supported: %s", n, refused_cards[k].why);
    NasCheck(rd, PETSC_FALSE, 0, "unknown card %s (docs/user/format-nastran.md lists the supported ones)", n);
  }
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Lines and card images */

static PetscErrorCode FlushCard(NasReader *rd)
{
  PetscFunctionBeginUser;
  if (!rd->open) PetscFunctionReturn(0);
  rd->open = PETSC_FALSE;
  PetscCall(DispatchCard(rd));
  PetscFunctionReturn(0);
}

/* Room for the fields of one line of n characters: at most 9 (name or marker, 8 data fields),
   at most n + 9 bytes of text with their terminators. */
static PetscErrorCode LineRoom(NasReader *rd, PetscInt n)
{
  PetscFunctionBeginUser;
  PetscCall(DeckGrow(sizeof(NasField), rd->nf + 9, &rd->cap_f, (void **)&rd->f));
  PetscCall(DeckGrow(1, (PetscInt64)rd->npool + n + 9, &rd->cap_pool, (void **)&rd->pool));
  PetscFunctionReturn(0);
}

/* Field text s[0..n) (trimmed) of the current line; LineRoom made room for it. */
static inline void AddField(NasReader *rd, const char *s, PetscInt n, PetscInt line)
{
  while (n > 0 && (s[0] == ' ' || s[0] == '\t')) s++, n--;
  while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t')) n--;
  memcpy(rd->pool + rd->npool, s, (size_t)n);
  rd->pool[rd->npool + n] = 0;
  rd->f[rd->nf].off       = rd->npool;
  rd->f[rd->nf].len       = n;
  rd->f[rd->nf].line      = line;
  rd->f[rd->nf].kind      = 0;
  rd->npool += n + 1;
  rd->nf++;
}

/* Start a new card named by the first field s[0..n) (upper-cased, '*' removed). */
static PetscErrorCode StartCard(NasReader *rd, const char *s, PetscInt n, CmsDeckSource src)
{
  char     tok[48];
  PetscInt k = 0;

  PetscFunctionBeginUser;
  PetscCall(FlushCard(rd));
  while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '*')) n--;
  while (n > 0 && s[0] == ' ') s++, n--;
  rd->src = src;
  for (k = 0; k < n && k < NAS_NAME_LEN - 1; k++) rd->name[k] = (char)toupper((unsigned char)s[k]);
  rd->name[k] = 0;
  for (PetscInt i = 0; i < n; i++)
    if (PetscUnlikely(!isalnum((unsigned char)s[i]) || i >= 8)) {
      Printable(s, n, tok);
      DeckCheck(rd->b, PETSC_FALSE, src, "'%s' is not a card name", tok);
    }
  if (PetscUnlikely(!isalpha((unsigned char)s[0]))) {
    Printable(s, n, tok);
    DeckCheck(rd->b, PETSC_FALSE, src, "'%s' is not a card name", tok);
  }
  rd->nf    = 1;
  rd->npool = 0;
  rd->f[0].off = rd->f[0].len = 0;
  rd->f[0].line               = src.line;
  rd->open                    = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* Tabs go to the next multiple of 8 columns; the expanded line in rd->line. */
static PetscErrorCode ExpandTabs(NasReader *rd, const char *s, PetscInt n, PetscInt *m)
{
  PetscInt k = 0;

  PetscFunctionBeginUser;
  PetscCall(DeckGrow(1, 8 * (PetscInt64)n + 9, &rd->cap_line, (void **)&rd->line)); /* a tab is at most 8 columns */
  for (PetscInt i = 0; i < n; i++) {
    if (s[i] == '\t') {
      do rd->line[k++] = ' ';
      while (k % 8);
    } else rd->line[k++] = s[i];
  }
  *m = k;
  PetscFunctionReturn(0);
}

/* One bulk-data line (comment removed, not blank). */
static PetscErrorCode BulkLine(NasReader *rd, const char *s, PetscInt n, CmsDeckSource src)
{
  const char *comma = memchr(s, ',', (size_t)n);
  const char *first;
  PetscInt    nfirst;
  PetscBool   large, cont;

  PetscFunctionBeginUser;
  if (comma) {
    /* free field: name or continuation marker, then up to 8 (4 large) data fields and an
       optional continuation field */
    const char *p = s, *end = s + n;
    PetscInt    ndata = 0, maxdata;
    first  = s;
    nfirst = (PetscInt)(comma - s);
    while (nfirst > 0 && (first[0] == ' ' || first[0] == '\t')) first++, nfirst--;
    while (nfirst > 0 && (first[nfirst - 1] == ' ' || first[nfirst - 1] == '\t')) nfirst--;
    large = (PetscBool)(nfirst > 0 && first[nfirst - 1] == '*');
    cont  = (PetscBool)(nfirst == 0 || first[0] == '+' || first[0] == '*');
    if (!cont) PetscCall(StartCard(rd, first, nfirst, src));
    else DeckCheck(rd->b, rd->open, src, "continuation line without a card before it");
    PetscCall(LineRoom(rd, n));
    maxdata = large ? 4 : 8;
    p       = comma + 1;
    for (;;) {
      const char *q   = memchr(p, ',', (size_t)(end - p));
      PetscInt    len = (PetscInt)((q ? q : end) - p);
      if (ndata < maxdata) AddField(rd, p, len, src.line);
      else {
        /* the field after the data is the continuation marker; nothing may follow it */
        DeckCheck(rd->b, !q, src, "%s: free-field line with more than %" PetscInt_FMT " data fields (a line holds the name, %" PetscInt_FMT " fields and a continuation field)", rd->name, maxdata, maxdata);
      }
      ndata++;
      if (!q) break;
      p = q + 1;
    }
    for (; ndata < maxdata; ndata++) AddField(rd, "", 0, src.line);
  } else {
    PetscInt m = n, w, nd;
    if (memchr(s, '\t', (size_t)n)) {
      PetscCall(ExpandTabs(rd, s, n, &m));
      s = rd->line;
    }
    first  = s;
    nfirst = PetscMin(m, 8);
    {
      PetscInt a = 0, z = nfirst;
      while (a < z && first[a] == ' ') a++;
      while (z > a && first[z - 1] == ' ') z--;
      large = (PetscBool)(z > a && first[z - 1] == '*');
      cont  = (PetscBool)(z == a || first[a] == '+' || first[a] == '*');
      if (!cont) PetscCall(StartCard(rd, first + a, z - a, src));
      else DeckCheck(rd->b, rd->open, src, "continuation line without a card before it");
    }
    PetscCall(LineRoom(rd, m));
    w  = large ? 16 : 8;
    nd = large ? 4 : 8;
    /* columns 73-80 hold the continuation field; anything past column 80 is ignored */
    for (PetscInt k = 0; k < nd; k++) {
      PetscInt c0 = 8 + k * w, c1 = c0 + w;
      if (c0 >= m) AddField(rd, "", 0, src.line);
      else AddField(rd, s + c0, PetscMin(c1, m) - c0, src.line);
    }
  }
  PetscFunctionReturn(0);
}

static PetscBool StartsWord(const char *s, PetscInt n, const char *word)
{
  size_t l;
  if (n < 1 || toupper((unsigned char)s[0]) != word[0]) return PETSC_FALSE;
  l = strlen(word);
  return (PetscBool)((size_t)n >= l && !strncasecmp(s, word, l) && ((size_t)n == l || !isalnum((unsigned char)s[l])));
}

static PetscErrorCode ReadFile(NasReader *rd, const char path[], CmsDeckSource from, PetscBool main_file);

/* INCLUDE 'path' (the quoted path may continue over lines; unquoted: the rest of the line). */
static PetscErrorCode Include(NasReader *rd, const char *s, PetscInt n, const char **next, const char *end, PetscInt *line, CmsDeckSource src)
{
  char     name[PETSC_MAX_PATH_LEN], path[PETSC_MAX_PATH_LEN];
  PetscInt k = 0, i = 7;

  PetscFunctionBeginUser;
  PetscCall(FlushCard(rd));
  while (i < n && (s[i] == ' ' || s[i] == '\t')) i++;
  if (i < n && (s[i] == '\'' || s[i] == '"')) {
    char        q = s[i++];
    const char *p = s + i, *e = s + n;
    for (;;) {
      while (p < e && *p != q) {
        DeckCheck(rd->b, k < PETSC_MAX_PATH_LEN - 1, src, "INCLUDE path too long");
        if (*p != '\r') name[k++] = *p;
        p++;
      }
      if (p < e) break;
      /* continue on the next line */
      DeckCheck(rd->b, *next < end, src, "INCLUDE: the quoted path is not closed");
      p = *next;
      e = memchr(p, '\n', (size_t)(end - p));
      if (!e) e = end;
      *next = e < end ? e + 1 : end;
      (*line)++;
      while (p < e && (*p == ' ' || *p == '\t')) p++;
    }
  } else {
    while (i < n && s[i] != ' ' && s[i] != '\t' && s[i] != '\r' && k < PETSC_MAX_PATH_LEN - 1) name[k++] = s[i++];
  }
  name[k] = 0;
  while (k > 0 && name[k - 1] == ' ') name[--k] = 0;
  DeckCheck(rd->b, k > 0, src, "INCLUDE without a file name");
  PetscCall(DeckIncludePath(rd->d->files[src.file], name, path, sizeof(path)));
  PetscCall(ReadFile(rd, path, src, PETSC_FALSE));
  PetscFunctionReturn(0);
}

/* Case control: record the first SPC = n. */
static void CaseControlLine(NasReader *rd, const char *s, PetscInt n)
{
  PetscInt   i = 0;
  PetscInt64 v = 0;
  PetscInt   j;

  while (i < n && (s[i] == ' ' || s[i] == '\t')) i++;
  if (!StartsWord(s + i, n - i, "SPC") || rd->d->case_spc >= 0) return;
  i += 3;
  while (i < n && (s[i] == ' ' || s[i] == '\t')) i++;
  if (i >= n || s[i] != '=') return;
  i++;
  while (i < n && (s[i] == ' ' || s[i] == '\t')) i++;
  j = i;
  while (j < n && isdigit((unsigned char)s[j])) j++;
  if (j > i && ParseInt(s + i, j - i, &v) && v > 0 && v <= IdMax()) rd->d->case_spc = (PetscInt)v;
}

static PetscErrorCode ReadFile(NasReader *rd, const char path[], CmsDeckSource from, PetscBool main_file)
{
  char          *buf = NULL, canon[PETSC_MAX_PATH_LEN];
  size_t         len;
  PetscInt       file, line = 0;
  PetscBool      bulk = (PetscBool)!main_file;
  PetscErrorCode ierr = 0;

  PetscFunctionBeginUser;
  if (!main_file) DeckCheck(rd->b, rd->depth < CMS_DECK_MAX_INCLUDE_DEPTH, from, "INCLUDE nested deeper than %d levels", CMS_DECK_MAX_INCLUDE_DEPTH);
  PetscCall(DeckReadFile(rd->b, path, from, &buf, &len));
  if (!realpath(path, canon)) PetscCall(PetscStrncpy(canon, path, sizeof(canon)));
  for (PetscInt k = 0; k < rd->depth; k++)
    if (!strcmp(rd->stack[k], canon)) {
      PetscCall(PetscFree(buf));
      DeckCheck(rd->b, PETSC_FALSE, from, "INCLUDE cycle: %s is already being read (it includes itself through this INCLUDE)", path);
    }
  PetscCall(PetscStrncpy(rd->stack[rd->depth++], canon, PETSC_MAX_PATH_LEN));
  ierr = DeckAddFile(rd->b, path, &file);
  if (!ierr && main_file) {
    /* a deck with BEGIN BULK has executive and case control before it; without, it is all bulk */
    const char *p = buf, *end = buf + len;
    bulk          = PETSC_TRUE;
    while (p < end) {
      const char *e = memchr(p, '\n', (size_t)(end - p)), *q = p;
      if (!e) e = end;
      while (q < e && (*q == ' ' || *q == '\t')) q++;
      if (StartsWord(q, (PetscInt)(e - q), "BEGIN")) {
        const char *r = q + 5;
        while (r < e && (*r == ' ' || *r == '\t')) r++;
        if (StartsWord(r, (PetscInt)(e - r), "BULK")) {
          bulk = PETSC_FALSE;
          break;
        }
      }
      p = e + 1;
    }
  }
  {
    const char *p = buf, *end = buf + len;
    while (!ierr && p < end && !rd->ended) {
      const char   *e = memchr(p, '\n', (size_t)(end - p)), *next;
      PetscInt      n;
      CmsDeckSource src;
      const char   *dollar, *q;
      if (!e) e = end;
      next = e < end ? e + 1 : end;
      line++;
      src.file = file;
      src.line = line;
      n        = (PetscInt)(e - p);
      if (n && p[n - 1] == '\r') n--;
      dollar = memchr(p, '$', (size_t)n);
      if (dollar) n = (PetscInt)(dollar - p);
      q = p;
      while (q < p + n && (*q == ' ' || *q == '\t')) q++;
      if (q == p + n) {
        p = next;
        continue;
      }
      if (!bulk) {
        if (StartsWord(q, (PetscInt)(p + n - q), "BEGIN")) {
          const char *r = q + 5;
          while (r < p + n && (*r == ' ' || *r == '\t')) r++;
          if (StartsWord(r, (PetscInt)(p + n - r), "BULK")) bulk = PETSC_TRUE;
        } else if (StartsWord(q, (PetscInt)(p + n - q), "INCLUDE")) ierr = DeckSkip(rd->b, "INCLUDE before BEGIN BULK", src);
        else CaseControlLine(rd, q, (PetscInt)(p + n - q));
        p = next;
        continue;
      }
      if (StartsWord(q, (PetscInt)(p + n - q), "ENDDATA")) {
        ierr = FlushCard(rd);
        rd->ended = PETSC_TRUE;
        break;
      }
      if (StartsWord(q, (PetscInt)(p + n - q), "INCLUDE")) {
        ierr = Include(rd, q, (PetscInt)(p + n - q), &next, end, &line, src);
        p    = next;
        continue;
      }
      if (StartsWord(q, (PetscInt)(p + n - q), "BEGIN")) {
        const char *r = q + 5;
        while (r < p + n && (*r == ' ' || *r == '\t')) r++;
        if (!StartsWord(r, (PetscInt)(p + n - r), "BULK")) {
          DeckFormat(rd->b, src, "BEGIN %.*s: superelement or auxiliary-model bulk data is not supported", (int)PetscMin(40, p + n - r), r);
          ierr = DeckFail(rd->b);
          break;
        }
        ierr = FlushCard(rd);
        if (!ierr) ierr = DeckSkip(rd->b, "BEGIN BULK", src);
        p = next;
        continue;
      }
      ierr = BulkLine(rd, p, n, src);
      p    = next;
    }
    if (!ierr) ierr = FlushCard(rd); /* a card does not continue into another file */
  }
  rd->depth--;
  PetscCall(PetscFree(buf));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Resolution: coordinate systems, nodes, THRU ranges, CONM2, beam orientation */

static PetscInt CoordIndex(DeckBuilder *b, PetscInt id)
{
  PetscInt lo = 0, hi = b->deck->ncoords - 1;
  while (lo <= hi) {
    PetscInt mid = lo + (hi - lo) / 2, v = b->deck->coords[b->coord_by_id[mid]].id;
    if (v == id) return b->coord_by_id[mid];
    if (v < id) lo = mid + 1;
    else hi = mid - 1;
  }
  return -1;
}

/* Rectangular local coordinates of a point given in a system's own coordinates. */
static void LocalRect(CmsDeckCoordType type, const PetscReal q[3], PetscReal p[3])
{
  const PetscReal deg = PETSC_PI / 180.0;
  switch (type) {
  case CMS_DECK_COORD_RECT: p[0] = q[0], p[1] = q[1], p[2] = q[2]; break;
  case CMS_DECK_COORD_CYL:
    p[0] = q[0] * PetscCosReal(q[1] * deg);
    p[1] = q[0] * PetscSinReal(q[1] * deg);
    p[2] = q[2];
    break;
  default:
    p[0] = q[0] * PetscSinReal(q[1] * deg) * PetscCosReal(q[2] * deg);
    p[1] = q[0] * PetscSinReal(q[1] * deg) * PetscSinReal(q[2] * deg);
    p[2] = q[0] * PetscCosReal(q[1] * deg);
    break;
  }
}

static void ToBasic(const CmsDeckCoord *c, const PetscReal q[3], PetscReal x[3])
{
  PetscReal p[3];
  LocalRect(c->type, q, p);
  for (PetscInt i = 0; i < 3; i++) x[i] = c->origin[i] + c->R[3 * i] * p[0] + c->R[3 * i + 1] * p[1] + c->R[3 * i + 2] * p[2];
}

/* T (row-major, basic <- local) of the system's local axes at the basic point x. */
static void LocalAxes(const CmsDeckCoord *c, const PetscReal x[3], PetscReal T[9])
{
  PetscReal p[3], L[9];

  for (PetscInt i = 0; i < 3; i++) p[i] = c->R[i] * (x[0] - c->origin[0]) + c->R[3 + i] * (x[1] - c->origin[1]) + c->R[6 + i] * (x[2] - c->origin[2]);
  if (c->type == CMS_DECK_COORD_RECT) {
    for (PetscInt i = 0; i < 9; i++) T[i] = c->R[i];
    return;
  }
  if (c->type == CMS_DECK_COORD_CYL) {
    /* e_r, e_theta, e_z at theta = atan2(y, x) (theta = 0 on the axis) */
    PetscReal th = PetscAtan2Real(p[1], p[0]), ct = PetscCosReal(th), st = PetscSinReal(th);
    PetscReal l[9] = {ct, -st, 0, st, ct, 0, 0, 0, 1};
    for (PetscInt i = 0; i < 9; i++) L[i] = l[i];
  } else {
    /* e_r, e_theta, e_phi at theta = polar angle from z, phi = azimuth */
    PetscReal r = PetscSqrtReal(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    PetscReal th = r > 0 ? PetscAcosReal(PetscMax(-1.0, PetscMin(1.0, p[2] / r))) : 0, ph = PetscAtan2Real(p[1], p[0]);
    PetscReal ct = PetscCosReal(th), st = PetscSinReal(th), cp = PetscCosReal(ph), sp = PetscSinReal(ph);
    PetscReal l[9] = {st * cp, ct * cp, -sp, st * sp, ct * sp, cp, ct, -st, 0};
    for (PetscInt i = 0; i < 9; i++) L[i] = l[i];
  }
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = 0; j < 3; j++) T[3 * i + j] = c->R[3 * i] * L[j] + c->R[3 * i + 1] * L[3 + j] + c->R[3 * i + 2] * L[6 + j];
}

static void Cross(const PetscReal a[3], const PetscReal b[3], PetscReal c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

static PetscReal Norm(const PetscReal a[3])
{
  return PetscSqrtReal(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

static const char *CordName(CmsDeckCoordType t)
{
  return t == CMS_DECK_COORD_RECT ? "CORD2R" : (t == CMS_DECK_COORD_CYL ? "CORD2C" : "CORD2S");
}

/* Resolve system i (its RID resolved): A, B, C to basic; z along AB, x in the plane ABC. */
static PetscErrorCode ResolveOne(DeckBuilder *b, PetscInt i, PetscInt ref)
{
  CmsDeckCoord *c = &b->deck->coords[i];
  PetscReal     q[3][3], x[3][3], z[3], xz[3], y[3], xx[3], nz, ny, scale;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < 3; k++) q[0][k] = c->origin[k], q[1][k] = c->R[k], q[2][k] = c->R[3 + k];
  for (PetscInt p = 0; p < 3; p++) {
    if (ref < 0)
      for (PetscInt k = 0; k < 3; k++) x[p][k] = q[p][k];
    else ToBasic(&b->deck->coords[ref], q[p], x[p]);
  }
  for (PetscInt k = 0; k < 3; k++) z[k] = x[1][k] - x[0][k], xz[k] = x[2][k] - x[0][k];
  nz    = Norm(z);
  scale = PetscMax(PetscMax(Norm(x[0]), Norm(x[1])), PetscMax(Norm(x[2]), nz));
  DeckCheck(b, nz > 1e-12 * scale && nz > 0, c->src, "%s %" PetscInt_FMT ": points A and B coincide (no z axis)", CordName(c->type), c->id);
  for (PetscInt k = 0; k < 3; k++) z[k] /= nz;
  Cross(z, xz, y);
  ny = Norm(y);
  DeckCheck(b, ny > 1e-10 * PetscMax(Norm(xz), scale) && ny > 0, c->src, "%s %" PetscInt_FMT ": point C lies on the z axis AB (no x-z plane)", CordName(c->type), c->id);
  for (PetscInt k = 0; k < 3; k++) y[k] /= ny;
  Cross(y, z, xx);
  for (PetscInt k = 0; k < 3; k++) {
    c->origin[k]   = x[0][k];
    c->R[3 * k]     = xx[k];
    c->R[3 * k + 1] = y[k];
    c->R[3 * k + 2] = z[k];
  }
  PetscFunctionReturn(0);
}

/* Every system resolved in RID-dependency order (any definition order); cycles and missing
   RIDs are errors. state: 0 pending, 1 on the current chain, 2 resolved. */
static PetscErrorCode ResolveCoords(DeckBuilder *b)
{
  CmsDeck  *d = b->deck;
  PetscInt *state, *chain;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(d->ncoords, &state));
  PetscCall(PetscMalloc1(d->ncoords, &chain));
  for (PetscInt i = 0; i < d->ncoords; i++) {
    PetscInt n = 0, cur = i;
    PetscErrorCode ierr = 0;
    while (state[cur] == 0) {
      PetscInt r;
      state[cur]  = 1;
      chain[n++]  = cur;
      if (d->coords[cur].rid == 0) break;
      r = CoordIndex(b, d->coords[cur].rid);
      if (r < 0) {
        DeckFormat(b, d->coords[cur].src, "%s %" PetscInt_FMT ": reference system RID %" PetscInt_FMT " is not defined", CordName(d->coords[cur].type), d->coords[cur].id, d->coords[cur].rid);
        ierr = DeckFail(b);
        break;
      }
      if (state[r] == 1) {
        DeckFormat(b, d->coords[cur].src, "%s %" PetscInt_FMT ": RID chain is circular (system %" PetscInt_FMT " depends on itself)", CordName(d->coords[cur].type), d->coords[cur].id, d->coords[r].id);
        ierr = DeckFail(b);
        break;
      }
      cur = r;
    }
    for (PetscInt k = n - 1; !ierr && k >= 0; k--) {
      PetscInt c = chain[k], r = d->coords[c].rid ? CoordIndex(b, d->coords[c].rid) : -1;
      ierr     = ResolveOne(b, c, r);
      state[c] = 2;
    }
    if (ierr) {
      PetscCall(PetscFree(state));
      PetscCall(PetscFree(chain));
      PetscCall(ierr);
    }
  }
  PetscCall(PetscFree(state));
  PetscCall(PetscFree(chain));
  PetscFunctionReturn(0);
}

static PetscErrorCode ResolveNodes(NasReader *rd)
{
  DeckBuilder *b = rd->b;
  CmsDeck     *d = b->deck;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(9 * (size_t)d->nnodes, &d->node_T));
  for (PetscInt i = 0; i < d->nnodes; i++) {
    PetscInt *cp = &d->node_cp[i], *cd = &d->node_cd[i];
    if (*cp == NAS_BLANK_INT) *cp = rd->has_grdset ? rd->grdset_cp : 0;
    if (*cd == NAS_BLANK_INT) *cd = rd->has_grdset ? rd->grdset_cd : 0;
    if (d->node_ps[i] == NAS_BLANK_INT) d->node_ps[i] = rd->has_grdset ? rd->grdset_ps : 0;
    if (*cp) {
      PetscInt  c = CoordIndex(b, *cp);
      PetscReal x[3];
      DeckCheck(b, c >= 0, d->node_src[i], "GRID %" PetscInt_FMT ": CP %" PetscInt_FMT " is not a defined coordinate system", d->node_id[i], *cp);
      ToBasic(&d->coords[c], &d->node_x[3 * i], x);
      for (PetscInt k = 0; k < 3; k++) d->node_x[3 * i + k] = x[k];
    }
  }
  for (PetscInt i = 0; i < d->nnodes; i++) {
    PetscReal *T = &d->node_T[9 * i];
    if (!d->node_cd[i]) {
      for (PetscInt k = 0; k < 9; k++) T[k] = (k % 4 == 0) ? 1.0 : 0.0;
      continue;
    }
    {
      PetscInt c = CoordIndex(b, d->node_cd[i]);
      DeckCheck(b, c >= 0, d->node_src[i], "GRID %" PetscInt_FMT ": CD %" PetscInt_FMT " is not a defined coordinate system", d->node_id[i], d->node_cd[i]);
      LocalAxes(&d->coords[c], &d->node_x[3 * i], T);
    }
  }
  /* GRID PS: permanent constraints, as supports of set 0 */
  for (PetscInt i = 0; i < d->nnodes; i++)
    if (d->node_ps[i]) PetscCall(DeckAddSpc(b, 0, 0, d->node_id[i], d->node_ps[i], d->node_src[i]));
  PetscFunctionReturn(0);
}

/* Expand a node list with THRU markers over the nodes that exist; a range without any node is
   an error. */
static PetscErrorCode ExpandList(DeckBuilder *b, const char *card, PetscInt id, CmsDeckSource src, PetscInt *n, PetscInt **list, PetscReal **w, PetscInt **comp)
{
  CmsDeck  *d = b->deck;
  PetscInt  m = 0, k = 0, *out, *oc = NULL;
  PetscReal *ow = NULL;
  PetscBool any = PETSC_FALSE;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < *n; i++)
    if ((*list)[i] == NAS_RANGE_MARK) any = PETSC_TRUE;
  if (!any) PetscFunctionReturn(0);
  for (PetscInt i = 0; i < *n; i++) {
    if ((*list)[i] != NAS_RANGE_MARK) {
      m++;
      continue;
    }
    {
      PetscInt lo = (*list)[i + 1], hi = (*list)[i + 2], a = 0, z = d->nnodes, cnt = 0;
      while (a < z) {
        PetscInt mid = (a + z) / 2;
        if (d->node_id[d->node_by_id[mid]] < lo) a = mid + 1;
        else z = mid;
      }
      for (; a < d->nnodes && d->node_id[d->node_by_id[a]] <= hi; a++) cnt++;
      DeckCheck(b, cnt > 0, src, "%s %" PetscInt_FMT ": no node in %" PetscInt_FMT " THRU %" PetscInt_FMT, card, id, lo, hi);
      m += cnt;
      i += 2;
    }
  }
  PetscCall(PetscMalloc1(m, &out));
  if (w) PetscCall(PetscMalloc1(m, &ow));
  if (comp) PetscCall(PetscMalloc1(m, &oc));
  for (PetscInt i = 0; i < *n; i++) {
    if ((*list)[i] != NAS_RANGE_MARK) {
      if (w) ow[k] = (*w)[i], oc[k] = (*comp)[i];
      out[k++] = (*list)[i];
      continue;
    }
    {
      PetscInt lo = (*list)[i + 1], hi = (*list)[i + 2], a = 0, z = d->nnodes;
      while (a < z) {
        PetscInt mid = (a + z) / 2;
        if (d->node_id[d->node_by_id[mid]] < lo) a = mid + 1;
        else z = mid;
      }
      for (; a < d->nnodes && d->node_id[d->node_by_id[a]] <= hi; a++) {
        if (w) ow[k] = (*w)[i], oc[k] = (*comp)[i];
        out[k++] = d->node_id[d->node_by_id[a]];
      }
      i += 2;
    }
  }
  PetscCall(PetscFree(*list));
  *list = out;
  *n    = m;
  if (w) {
    PetscCall(PetscFree(*w));
    PetscCall(PetscFree(*comp));
    *w    = ow;
    *comp = oc;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ExpandRanges(NasReader *rd)
{
  DeckBuilder *b = rd->b;
  CmsDeck     *d = b->deck;

  PetscFunctionBeginUser;
  for (PetscInt r = 0; r < rd->nranges; r++) {
    NasRange *g = &rd->ranges[r];
    PetscInt  a = 0, z = d->nnodes, cnt = 0, set = -1;
    char      name[CMS_NAME_LEN];
    while (a < z) {
      PetscInt mid = (a + z) / 2;
      if (d->node_id[d->node_by_id[mid]] < g->lo) a = mid + 1;
      else z = mid;
    }
    if (g->kind == 2) {
      snprintf(name, sizeof(name), "set1:%" PetscInt_FMT, g->sid);
      PetscCall(DeckGetBSet(b, name, g->src, PETSC_FALSE, &set));
    }
    for (; a < d->nnodes && d->node_id[d->node_by_id[a]] <= g->hi; a++, cnt++) {
      PetscInt id = d->node_id[d->node_by_id[a]];
      if (g->kind == 0) PetscCall(DeckAddSpc(b, g->sid, 0, id, g->mask, g->src));
      else if (g->kind == 1) PetscCall(DeckAddAset(b, id, g->mask, g->src));
      else PetscCall(DeckBSetAdd(b, set, PETSC_FALSE, id));
    }
    DeckCheck(b, cnt > 0, g->src, "%s: no node in %" PetscInt_FMT " THRU %" PetscInt_FMT, g->kind == 0 ? "SPC1" : (g->kind == 1 ? "ASET1" : "SET1"), g->lo, g->hi);
  }
  for (PetscInt i = 0; i < d->nrbe2; i++) PetscCall(ExpandList(b, "RBE2", d->rbe2[i].id, d->rbe2[i].src, &d->rbe2[i].ndep, &d->rbe2[i].dep, NULL, NULL));
  for (PetscInt i = 0; i < d->nrbe3; i++) PetscCall(ExpandList(b, "RBE3", d->rbe3[i].id, d->rbe3[i].src, &d->rbe3[i].n, &d->rbe3[i].nodes, &d->rbe3[i].w, &d->rbe3[i].comp));
  PetscFunctionReturn(0);
}

/* CONM2 offsets and inertia to basic: CID -1 (X is the centre in basic), 0, or a rectangular
   system (x_basic = R x, I_basic = R I R^T). */
static PetscErrorCode ResolveMasses(DeckBuilder *b)
{
  CmsDeck *d = b->deck;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < d->nmasses; i++) {
    CmsDeckMass    *m = &d->masses[i];
    const PetscReal *ic = m->i_card;
    /* Nastran's form: products of inertia enter with a minus sign */
    PetscReal        In[9] = {ic[0], -ic[1], -ic[3], -ic[1], ic[2], -ic[4], -ic[3], -ic[4], ic[5]};
    PetscReal        R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (m->cid > 0) {
      PetscInt c = CoordIndex(b, m->cid);
      DeckCheck(b, c >= 0, m->src, "CONM2 %" PetscInt_FMT ": CID %" PetscInt_FMT " is not a defined coordinate system", m->id, m->cid);
      DeckCheck(b, d->coords[c].type == CMS_DECK_COORD_RECT, m->src, "CONM2 %" PetscInt_FMT ": CID %" PetscInt_FMT " is a %s system: offsets and inertia in cylindrical or spherical systems are not supported (use a CORD2R)", m->id, m->cid, CordName(d->coords[c].type));
      for (PetscInt k = 0; k < 9; k++) R[k] = d->coords[c].R[k];
    }
    for (PetscInt r = 0; r < 3; r++) {
      if (m->cid == -1) m->offset[r] = m->x_card[r] - d->node_x[3 * m->node + r];
      else m->offset[r] = R[3 * r] * m->x_card[0] + R[3 * r + 1] * m->x_card[1] + R[3 * r + 2] * m->x_card[2];
    }
    for (PetscInt r = 0; r < 3; r++)
      for (PetscInt s = 0; s < 3; s++) {
        PetscReal v = 0;
        for (PetscInt k = 0; k < 3; k++)
          for (PetscInt l = 0; l < 3; l++) v += R[3 * r + k] * In[3 * k + l] * R[3 * s + l];
        m->inertia[3 * r + s] = v;
      }
  }
  PetscFunctionReturn(0);
}

/* Beam orientation vectors in basic: G0 - GA, or X in GA's displacement system (OFFT 'G') or
   basic ('B'); never parallel to the axis. */
static PetscErrorCode ResolveBeams(DeckBuilder *b)
{
  CmsDeck *d = b->deck;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < d->nbeams; i++) {
    CmsDeckBeam *bm = &d->beams[i];
    PetscInt     e = bm->elem, ga = d->elem_nodes[d->elem_ptr[e]], gb = d->elem_nodes[d->elem_ptr[e] + 1];
    PetscReal    axis[3], v[3], c[3];
    const char  *card = CmsDeckElemKindNames[d->elem_kind[e]];
    for (PetscInt k = 0; k < 3; k++) axis[k] = d->node_x[3 * gb + k] - d->node_x[3 * ga + k];
    if (bm->g0 >= 0)
      for (PetscInt k = 0; k < 3; k++) v[k] = d->node_x[3 * bm->g0 + k] - d->node_x[3 * ga + k];
    else if (b->beam_offt[i][0] == 'G') {
      const PetscReal *T = &d->node_T[9 * ga];
      for (PetscInt k = 0; k < 3; k++) v[k] = T[3 * k] * bm->v[0] + T[3 * k + 1] * bm->v[1] + T[3 * k + 2] * bm->v[2];
    } else
      for (PetscInt k = 0; k < 3; k++) v[k] = bm->v[k];
    DeckCheck(b, Norm(axis) > 0, d->elem_src[e], "%s %" PetscInt_FMT ": zero length (GA and GB at the same point)", card, d->elem_id[e]);
    Cross(axis, v, c);
    DeckCheck(b, Norm(c) > 1e-8 * Norm(axis) * Norm(v) && Norm(v) > 0, d->elem_src[e], "%s %" PetscInt_FMT ": the orientation vector is zero or parallel to the beam axis", card, d->elem_id[e]);
    for (PetscInt k = 0; k < 3; k++) bm->v[k] = v[k];
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode NastranRead(NasReader *rd, const char path[])
{
  DeckBuilder  *b    = rd->b;
  CmsDeckSource none = {-1, 0};

  PetscFunctionBeginUser;
  PetscCall(ReadFile(rd, path, none, PETSC_TRUE));
  PetscCall(DeckFinishIds(b));
  PetscCall(ResolveCoords(b));
  PetscCall(ResolveNodes(rd));
  PetscCall(ExpandRanges(rd));
  PetscCall(DeckFinishRefs(b));
  PetscCall(ResolveMasses(b));
  PetscCall(ResolveBeams(b));
  PetscCall(DeckFinishSets(b));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckLoadNastran(const char path[], CmsDeck *deck)
{
  DeckBuilder    b;
  NasReader      rd;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCheck(path && deck, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "CmsDeckLoadNastran: NULL argument");
  PetscCall(DeckBuilderBegin(deck, CMS_DECK_NASTRAN, &b));
  PetscCall(PetscMemzero(&rd, sizeof(rd)));
  rd.b           = &b;
  rd.d           = deck;
  ierr           = DeckGrow(sizeof(NasField), 32, &rd.cap_f, (void **)&rd.f);
  if (!ierr) ierr = NastranRead(&rd, path);
  PetscCall(PetscFree(rd.f));
  PetscCall(PetscFree(rd.pool));
  PetscCall(PetscFree(rd.line));
  PetscCall(PetscFree(rd.ranges));
  PetscCall(PetscFree(rd.tmp_i));
  PetscCall(PetscFree(rd.tmp_c));
  PetscCall(PetscFree(rd.tmp_r));
  PetscCall(DeckBuilderDestroy(&b));
  if (ierr) PetscCall(CmsDeckDestroy(deck));
  PetscCall(ierr);
  PetscCall(PetscInfo(NULL, "%s: %" PetscInt_FMT " nodes, %" PetscInt_FMT " elements\n", path, deck->nnodes, deck->nelems));
  PetscFunctionReturn(0);
}
