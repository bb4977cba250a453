/* Reader for Abaqus / CalculiX input (docs/user/format-abaqus.md), serial.

   Lines are keyword lines ("*KEYWORD, PARAM=value, ..."; continued when they end with a comma),
   comment lines ("**") or data lines of the keyword above them (comma-separated; an element's
   data continues over lines until it has all its nodes). Keywords, parameters, set and
   material names are case-insensitive. Model data is read up to the first *STEP; inside
   *STEP ... *END STEP every keyword is skipped and counted except *BOUNDARY, which is recorded
   with its step number. Sets, section assignments and boundary conditions are resolved when
   the whole deck has been read, with the sets' final contents. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "deck_impl.h"

#define ABQ_MAX_PARAMS 32
#define ABQ_KEY_LEN    64
#define ABQ_MAX_TOKENS 64
#define ABQ_MAX_ID     999999999
#define ABQ_MAX_GENERATE 10000000 /* ids of one GENERATE line */

typedef enum {
  ABQ_SKIP,
  ABQ_NODE,
  ABQ_ELEMENT,
  ABQ_NSET,
  ABQ_ELSET,
  ABQ_ELASTIC,
  ABQ_DENSITY,
  ABQ_SOLID_SECTION,
  ABQ_SHELL_SECTION,
  ABQ_BOUNDARY,
  ABQ_NONE /* no data lines allowed */
} AbqMode;

/* A *BOUNDARY entry, resolved at the end: a node id or a node set name. */
typedef struct {
  PetscInt      node, mask, step;
  char          set[CMS_NAME_LEN];
  CmsDeckSource src;
} AbqBc;

typedef struct {
  const char     *name;
  CmsDeckElemKind kind;
  CmsElemType     type;
} AbqElemType;

static const AbqElemType abq_types[] = {
  {"C3D4",   CMS_DECK_C3D4,   CMS_ELEM_TET4  },
  {"C3D10",  CMS_DECK_C3D10,  CMS_ELEM_TET10 },
  {"C3D8",   CMS_DECK_C3D8,   CMS_ELEM_HEX8  },
  {"C3D8R",  CMS_DECK_C3D8R,  CMS_ELEM_HEX8  },
  {"C3D8I",  CMS_DECK_C3D8I,  CMS_ELEM_HEX8  },
  {"C3D20",  CMS_DECK_C3D20,  CMS_ELEM_HEX20 },
  {"C3D20R", CMS_DECK_C3D20R, CMS_ELEM_HEX20 },
  {"C3D6",   CMS_DECK_C3D6,   CMS_ELEM_WEDGE6},
  {"S3",     CMS_DECK_S3,     CMS_ELEM_TRI3  },
  {"S4",     CMS_DECK_S4,     CMS_ELEM_QUAD4 },
  {"S4R",    CMS_DECK_S4R,    CMS_ELEM_QUAD4 },
  {NULL,     CMS_DECK_NKINDS, CMS_ELEM_NTYPES}
};

typedef struct {
  DeckBuilder *b;
  CmsDeck     *d;
  PetscInt     depth;
  char         stack[CMS_DECK_MAX_INCLUDE_DEPTH + 1][PETSC_MAX_PATH_LEN];
  /* the current keyword */
  char          kw[ABQ_KEY_LEN];
  CmsDeckSource kwsrc;
  PetscInt      nparam;
  char          pkey[ABQ_MAX_PARAMS][ABQ_KEY_LEN];
  char          pval[ABQ_MAX_PARAMS][CMS_NAME_LEN];
  AbqMode       mode;
  PetscInt      ndata; /* data lines read for the keyword */
  PetscInt      step;  /* 0 model data, k inside the k-th *STEP */
  CmsDeckSource stepsrc;
  PetscBool     in_step;
  /* keyword state */
  PetscInt        mat;        /* current *MATERIAL (index), -1 none */
  PetscInt        set;        /* target builder set (of *NSET, *ELSET, NSET= of *NODE, ELSET= of *ELEMENT), -1 none */
  PetscBool       generate;
  PetscBool       elset_nodes; /* *NSET, ELSET=: nodes of the listed elements */
  const AbqElemType *etype;
  PetscInt        rec[CMS_ELEM_MAX_NODES + 1], nrec;
  CmsDeckSource   recsrc;
  PetscInt        prop;       /* current section (index), -1 */
  /* boundary conditions, resolved at the end */
  AbqBc   *bcs;
  PetscInt nbcs, cap_bcs;
  /* tokens of the current data line */
  PetscInt    ntok;
  const char *tok[ABQ_MAX_TOKENS];
  PetscInt    toklen[ABQ_MAX_TOKENS];
  PetscBool   trailing_comma;
  /* joined keyword line */
  char    *kwline;
  PetscInt cap_kwline;
} AbqReader;

static void Printable(const char *s, PetscInt n, char out[48])
{
  PetscInt k = 0;
  for (PetscInt i = 0; i < n && k < 40; i++) out[k++] = isprint((unsigned char)s[i]) ? s[i] : '?';
  if (n > 40) out[k++] = '.', out[k++] = '.', out[k++] = '.';
  out[k] = 0;
}

/* Token k as printable text, for messages (evaluated only when a check fails). */
static const char *TokText(const AbqReader *rd, PetscInt k, char out[48])
{
  Printable(rd->tok[k], rd->toklen[k], out);
  return out;
}

/* "<file>:<line>: *KEYWORD: " + message */
#define AbqCheck(rd, cond, src, ...) \
  do { \
    if (PetscUnlikely(!(cond))) { \
      size_t n_ = (size_t)snprintf((rd)->b->msg, sizeof((rd)->b->msg), "%s:%" PetscInt_FMT ": *%s: ", (rd)->d->files[(src).file], (src).line, (rd)->kw); \
      if (n_ < sizeof((rd)->b->msg)) snprintf((rd)->b->msg + n_, sizeof((rd)->b->msg) - n_, __VA_ARGS__); \
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s", (rd)->b->msg); \
    } \
  } while (0)

static PetscBool ParseInt(const char *s, PetscInt n, PetscInt64 *v)
{
  PetscInt   i   = 0;
  PetscBool  neg = PETSC_FALSE;
  PetscInt64 val = 0;

  if (n > 0 && (s[0] == '+' || s[0] == '-')) neg = (PetscBool)(s[i++] == '-');
  if (i >= n) return PETSC_FALSE;
  for (; i < n; i++) {
    if (s[i] < '0' || s[i] > '9') return PETSC_FALSE;
    if (val > 100000000000LL) return PETSC_FALSE;
    val = 10 * val + (s[i] - '0');
  }
  *v = neg ? -val : val;
  return PETSC_TRUE;
}

/* A real: C/Fortran syntax (integers allowed; D exponents accepted). */
static PetscBool ParseReal(const char *s, PetscInt n, PetscReal *v)
{
  char   buf[64], *end;
  double val;

  if (n <= 0 || n > 60) return PETSC_FALSE;
  if (DeckFastReal(s, n, v)) return PETSC_TRUE; /* the usual decimal, without strtod */
  for (PetscInt i = 0; i < n; i++) {
    char c = s[i];
    if (!((c >= '0' && c <= '9') || c == '.' || c == '+' || c == '-' || c == 'e' || c == 'E' || c == 'd' || c == 'D')) return PETSC_FALSE;
    buf[i] = (c == 'd' || c == 'D') ? 'e' : c;
  }
  buf[n] = 0;
  val = strtod(buf, &end);
  if (*end || end == buf || !isfinite(val)) return PETSC_FALSE;
  *v = (PetscReal)val;
  return PETSC_TRUE;
}

static PetscErrorCode TokInt(AbqReader *rd, PetscInt k, const char *what, PetscInt64 lo, PetscInt64 hi, CmsDeckSource src, PetscInt *v)
{
  PetscInt64 val;
  char       t[48];

  PetscFunctionBeginUser;
  AbqCheck(rd, k < rd->ntok && rd->toklen[k] > 0, src, "%s is missing (entry %" PetscInt_FMT ")", what, k + 1);
  AbqCheck(rd, ParseInt(rd->tok[k], rd->toklen[k], &val), src, "%s: expected an integer, found '%s'", what, TokText(rd, k, t));
  AbqCheck(rd, val >= lo && val <= hi, src, "%s = %s out of range [%" PetscInt64_FMT ", %" PetscInt64_FMT "]", what, TokText(rd, k, t), lo, hi);
  *v = (PetscInt)val;
  PetscFunctionReturn(0);
}

static PetscErrorCode TokReal(AbqReader *rd, PetscInt k, const char *what, PetscBool required, PetscReal def, CmsDeckSource src, PetscReal *v)
{
  char t[48];

  PetscFunctionBeginUser;
  if (k >= rd->ntok || rd->toklen[k] == 0) {
    AbqCheck(rd, !required, src, "%s is missing (entry %" PetscInt_FMT ")", what, k + 1);
    *v = def;
    PetscFunctionReturn(0);
  }
  AbqCheck(rd, ParseReal(rd->tok[k], rd->toklen[k], v), src, "%s: expected a number, found '%s'", what, TokText(rd, k, t));
  PetscFunctionReturn(0);
}

/* Split a data line into comma-separated tokens (trimmed). */
static PetscErrorCode Tokenize(AbqReader *rd, const char *s, PetscInt n, CmsDeckSource src)
{
  const char *p = s, *end = s + n;

  PetscFunctionBeginUser;
  rd->ntok           = 0;
  rd->trailing_comma = PETSC_FALSE;
  for (;;) {
    const char *q = memchr(p, ',', (size_t)(end - p)), *a = p, *z = q ? q : end;
    while (a < z && (*a == ' ' || *a == '\t')) a++;
    while (z > a && (z[-1] == ' ' || z[-1] == '\t')) z--;
    if (!q && a == z && rd->ntok > 0) {
      rd->trailing_comma = PETSC_TRUE;
      break;
    }
    AbqCheck(rd, rd->ntok < ABQ_MAX_TOKENS, src, "data line with more than %d entries", ABQ_MAX_TOKENS);
    rd->tok[rd->ntok]    = a;
    rd->toklen[rd->ntok] = (PetscInt)(z - a);
    rd->ntok++;
    if (!q) break;
    p = q + 1;
  }
  PetscFunctionReturn(0);
}

static const char *Param(const AbqReader *rd, const char *key)
{
  for (PetscInt i = 0; i < rd->nparam; i++)
    if (!strcmp(rd->pkey[i], key)) return rd->pval[i];
  return NULL;
}

/* Every parameter of the keyword must be one it accepts (listed in `known`, NULL-terminated). */
static PetscErrorCode CheckParams(AbqReader *rd, const char *const known[])
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < rd->nparam; i++) {
    PetscBool ok = PETSC_FALSE;
    for (PetscInt k = 0; known[k] && !ok; k++) ok = (PetscBool)!strcmp(known[k], rd->pkey[i]);
    AbqCheck(rd, ok, rd->kwsrc, "parameter %s is not supported", rd->pkey[i]);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode RequireParam(AbqReader *rd, const char *key, const char **val)
{
  PetscFunctionBeginUser;
  *val = Param(rd, key);
  AbqCheck(rd, *val && (*val)[0], rd->kwsrc, "parameter %s= is required", key);
  PetscFunctionReturn(0);
}

/* Parse "*NAME, K1=V1, K2, ..." (joined continuation lines) into kw and the parameters. */
static PetscErrorCode ParseKeyword(AbqReader *rd, const char *s, PetscInt n)
{
  const char *p = s + 1, *end = s + n, *q;
  PetscInt    k = 0;

  PetscFunctionBeginUser;
  rd->nparam = 0;
  q          = memchr(p, ',', (size_t)(end - p));
  if (!q) q = end;
  while (p < q && (*p == ' ' || *p == '\t')) p++;
  for (const char *c = p; c < q; c++) {
    char u = (char)toupper((unsigned char)*c);
    if (u == '\t') u = ' ';
    if (u == ' ' && (k == 0 || rd->kw[k - 1] == ' ')) continue;
    if (k < ABQ_KEY_LEN - 1) rd->kw[k++] = u;
  }
  while (k > 0 && rd->kw[k - 1] == ' ') k--;
  rd->kw[k] = 0;
  {
    char t[48];
    Printable(s, n, t);
    AbqCheck(rd, k > 0 && isalpha((unsigned char)rd->kw[0]), rd->kwsrc, "'%s' is not a keyword line", t);
  }
  p = q;
  while (p < end) {
    const char *a, *z, *eq;
    PetscInt    kl = 0, vl = 0;
    p++; /* the comma */
    q = memchr(p, ',', (size_t)(end - p));
    if (!q) q = end;
    a = p;
    z = q;
    while (a < z && (*a == ' ' || *a == '\t')) a++;
    while (z > a && (z[-1] == ' ' || z[-1] == '\t')) z--;
    p = q;
    if (a == z) continue;
    AbqCheck(rd, rd->nparam < ABQ_MAX_PARAMS, rd->kwsrc, "more than %d parameters", ABQ_MAX_PARAMS);
    eq = memchr(a, '=', (size_t)(z - a));
    for (const char *c = a; c < (eq ? eq : z); c++) {
      char u = (char)toupper((unsigned char)*c);
      if (u == '\t') u = ' ';
      if (u == ' ' && (kl == 0 || rd->pkey[rd->nparam][kl - 1] == ' ')) continue;
      if (kl < ABQ_KEY_LEN - 1) rd->pkey[rd->nparam][kl++] = u;
    }
    while (kl > 0 && rd->pkey[rd->nparam][kl - 1] == ' ') kl--;
    rd->pkey[rd->nparam][kl] = 0;
    if (eq) {
      const char *va = eq + 1, *vz = z;
      while (va < vz && (*va == ' ' || *va == '\t')) va++;
      if (vz - va >= 2 && *va == '"' && vz[-1] == '"') va++, vz--;
      AbqCheck(rd, vz - va < CMS_NAME_LEN, rd->kwsrc, "value of %s too long", rd->pkey[rd->nparam]);
      for (const char *c = va; c < vz; c++) rd->pval[rd->nparam][vl++] = *c;
    }
    rd->pval[rd->nparam][vl] = 0;
    AbqCheck(rd, kl > 0, rd->kwsrc, "empty parameter name");
    rd->nparam++;
  }
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Keywords */

static PetscErrorCode FinishElementRecord(AbqReader *rd)
{
  PetscFunctionBeginUser;
  if (rd->mode == ABQ_ELEMENT && rd->nrec > 0) {
    PetscInt nn = CmsElemNumNodes(rd->etype->type);
    AbqCheck(rd, rd->nrec == nn + 1, rd->recsrc, "element %" PetscInt_FMT ": %" PetscInt_FMT " nodes, %s has %" PetscInt_FMT, rd->rec[0], rd->nrec - 1, rd->etype->name, nn);
  }
  rd->nrec = 0;
  PetscFunctionReturn(0);
}

static const char *const skip_model[] = {"HEADING", "PREPRINT", "RESTART", "PHYSICAL CONSTANTS", "AMPLITUDE", "SURFACE", "SECTION CONTROLS", "HOURGLASS STIFFNESS", "INITIAL CONDITIONS", "FILE FORMAT", "NODE OUTPUT", "ELEMENT OUTPUT", "OUTPUT", "NODE FILE", "EL FILE", "NODE PRINT", "EL PRINT", "EXPANSION", "CONDUCTIVITY", "SPECIFIC HEAT", "PLASTIC", "DAMPING", "SURFACE INTERACTION", "FRICTION", "TIME POINTS", "DEPVAR", NULL};

typedef struct {
  const char *name, *why;
} AbqRefused;
static const AbqRefused refused_kw[] = {
  {"PART",                  "parts and assemblies are not supported: give a flat input file (no *PART/*ASSEMBLY/*INSTANCE)"},
  {"END PART",              "parts and assemblies are not supported: give a flat input file (no *PART/*ASSEMBLY/*INSTANCE)"},
  {"ASSEMBLY",              "parts and assemblies are not supported: give a flat input file (no *PART/*ASSEMBLY/*INSTANCE)"},
  {"END ASSEMBLY",          "parts and assemblies are not supported: give a flat input file (no *PART/*ASSEMBLY/*INSTANCE)"},
  {"INSTANCE",              "parts and assemblies are not supported: give a flat input file (no *PART/*ASSEMBLY/*INSTANCE)"},
  {"END INSTANCE",          "parts and assemblies are not supported: give a flat input file (no *PART/*ASSEMBLY/*INSTANCE)"},
  {"ORIENTATION",           "material orientations are not supported (isotropic materials only)"},
  {"TRANSFORM",             "transformed nodal coordinate systems are not supported (boundary conditions and DOFs are in the global system)"},
  {"SYSTEM",                "local coordinate systems for node input are not supported"},
  {"NCOPY",                 "node generation is not supported"},
  {"NGEN",                  "node generation is not supported"},
  {"NFILL",                 "node generation is not supported"},
  {"ELGEN",                 "element generation is not supported"},
  {"EQUATION",              "linear constraints are not supported"},
  {"MPC",                   "multipoint constraints are not supported"},
  {"TIE",                   "tie constraints are not supported"},
  {"COUPLING",              "coupling constraints are not supported (flexcms spiders come from options)"},
  {"KINEMATIC COUPLING",    "coupling constraints are not supported (flexcms spiders come from options)"},
  {"RIGID BODY",            "rigid bodies are not supported"},
  {"CONTACT PAIR",          "contact is not supported"},
  {"CONTACT",               "contact is not supported"},
  {"MASS",                  "point masses (*MASS) are not supported in Abaqus input"},
  {"ROTARY INERTIA",        "point masses are not supported in Abaqus input"},
  {"SPRING",                "springs are not supported"},
  {"DASHPOT",               "dashpots are not supported"},
  {"BEAM SECTION",          "beam sections are not supported in Abaqus input"},
  {"BEAM GENERAL SECTION",  "beam sections are not supported in Abaqus input"},
  {"MEMBRANE SECTION",      "membrane sections are not supported"},
  {"SHELL GENERAL SECTION", "general shell sections are not supported (use *SHELL SECTION)"},
  {"HYPERELASTIC",          "only linear isotropic *ELASTIC materials are supported"},
  {"USER MATERIAL",         "only linear isotropic *ELASTIC materials are supported"},
  {"DISTRIBUTION",          "distributions are not supported"},
  {"SUBMODEL",              "submodels are not supported"},
  {"MATRIX",                "matrix input is not supported"},
  {"SUBSTRUCTURE",          "substructures are not supported"},
  {NULL,                    NULL                                                                                                    }
};

static PetscErrorCode KwNode(AbqReader *rd)
{
  static const char *const known[] = {"NSET", "SYSTEM", NULL};
  const char              *sys, *nset;

  PetscFunctionBeginUser;
  PetscCall(CheckParams(rd, known));
  sys = Param(rd, "SYSTEM");
  AbqCheck(rd, !sys || !strcasecmp(sys, "R"), rd->kwsrc, "SYSTEM=%s: only rectangular node coordinates (SYSTEM=R) are supported", sys);
  rd->set = -1;
  if ((nset = Param(rd, "NSET"))) PetscCall(DeckGetBSet(rd->b, nset, rd->kwsrc, PETSC_TRUE, &rd->set));
  rd->mode = ABQ_NODE;
  PetscFunctionReturn(0);
}

static PetscErrorCode KwElement(AbqReader *rd)
{
  static const char *const known[] = {"TYPE", "ELSET", NULL};
  const char              *type, *elset;

  PetscFunctionBeginUser;
  PetscCall(CheckParams(rd, known));
  PetscCall(RequireParam(rd, "TYPE", &type));
  rd->etype = NULL;
  for (PetscInt k = 0; abq_types[k].name && !rd->etype; k++)
    if (!strcasecmp(abq_types[k].name, type)) rd->etype = &abq_types[k];
  AbqCheck(rd, strcasecmp(type, "C3D15"), rd->kwsrc, "TYPE=C3D15 (15-node wedge) is not in flexcms' element library (wedge6 only)");
  AbqCheck(rd, strncasecmp(type, "B3", 2) && strncasecmp(type, "B2", 2), rd->kwsrc, "TYPE=%s: beam elements are not supported in Abaqus input", type);
  AbqCheck(rd, rd->etype, rd->kwsrc, "TYPE=%s is not supported (supported: C3D4 C3D10 C3D8 C3D8R C3D8I C3D20 C3D20R C3D6 S3 S4 S4R)", type);
  rd->set = -1;
  if ((elset = Param(rd, "ELSET"))) PetscCall(DeckGetBSet(rd->b, elset, rd->kwsrc, PETSC_TRUE, &rd->set));
  rd->mode = ABQ_ELEMENT;
  rd->nrec = 0;
  PetscFunctionReturn(0);
}

static PetscErrorCode KwSet(AbqReader *rd, PetscBool elset)
{
  static const char *const known_n[] = {"NSET", "GENERATE", "ELSET", "UNSORTED", "INTERNAL", NULL};
  static const char *const known_e[] = {"ELSET", "GENERATE", "UNSORTED", "INTERNAL", NULL};
  const char              *name;

  PetscFunctionBeginUser;
  PetscCall(CheckParams(rd, elset ? known_e : known_n));
  PetscCall(RequireParam(rd, elset ? "ELSET" : "NSET", &name));
  PetscCall(DeckGetBSet(rd->b, name, rd->kwsrc, PETSC_TRUE, &rd->set));
  rd->generate    = (PetscBool)(Param(rd, "GENERATE") != NULL);
  rd->elset_nodes = (PetscBool)(!elset && Param(rd, "ELSET") != NULL);
  AbqCheck(rd, !(rd->generate && rd->elset_nodes), rd->kwsrc, "GENERATE and ELSET= together are not supported");
  if (rd->elset_nodes) {
    /* the nodes of an element set: its elements' nodes are added when the deck is finished,
       through the element list of this set's helper "<name>" entry */
    PetscInt src;
    PetscCall(DeckGetBSet(rd->b, Param(rd, "ELSET"), rd->kwsrc, PETSC_FALSE, &src));
    AbqCheck(rd, src >= 0, rd->kwsrc, "ELSET=%s is not defined", Param(rd, "ELSET"));
    for (PetscInt i = 0; i < rd->b->bsets[src].ne; i++) PetscCall(DeckBSetAdd(rd->b, rd->set, PETSC_TRUE, rd->b->bsets[src].eid[i]));
  }
  rd->mode = elset ? ABQ_ELSET : ABQ_NSET;
  if (rd->elset_nodes) rd->mode = ABQ_NONE;
  PetscFunctionReturn(0);
}

static PetscErrorCode KwMaterial(AbqReader *rd)
{
  static const char *const known[] = {"NAME", NULL};
  const char              *name;
  CmsDeckMat               m;

  PetscFunctionBeginUser;
  PetscCall(CheckParams(rd, known));
  PetscCall(RequireParam(rd, "NAME", &name));
  for (PetscInt i = 0; i < rd->d->nmats; i++) AbqCheck(rd, strcasecmp(rd->d->mats[i].name, name), rd->kwsrc, "material %s defined twice (first at %s:%" PetscInt_FMT ")", name, rd->d->files[rd->d->mats[i].src.file], rd->d->mats[i].src.line);
  PetscCall(PetscMemzero(&m, sizeof(m)));
  m.id  = rd->d->nmats + 1;
  m.src = rd->kwsrc;
  PetscCall(PetscStrncpy(m.name, name, sizeof(m.name)));
  m.E = m.G = m.nu = m.rho = NAN; /* checked when the material is complete */
  PetscCall(DeckAddMat(rd->b, &m, DeckHash(DECK_HASH_INIT, &m.id, sizeof(m.id))));
  rd->mat  = rd->d->nmats - 1;
  rd->mode = ABQ_NONE;
  PetscFunctionReturn(0);
}

static PetscErrorCode KwSection(AbqReader *rd, PetscBool shell)
{
  static const char *const known_s[] = {"ELSET", "MATERIAL", "ORIENTATION", "CONTROLS", NULL};
  static const char *const known_h[] = {"ELSET", "MATERIAL", "ORIENTATION", "OFFSET", "SECTION INTEGRATION", "CONTROLS", NULL};
  const char              *elset, *mat, *off;
  CmsDeckProp              p;
  DeckBuilder             *b = rd->b;

  PetscFunctionBeginUser;
  PetscCall(CheckParams(rd, shell ? known_h : known_s));
  PetscCall(RequireParam(rd, "ELSET", &elset));
  AbqCheck(rd, !Param(rd, "COMPOSITE"), rd->kwsrc, "composite sections are not supported");
  PetscCall(RequireParam(rd, "MATERIAL", &mat));
  AbqCheck(rd, !Param(rd, "ORIENTATION"), rd->kwsrc, "ORIENTATION= is not supported (isotropic materials only)");
  off = Param(rd, "OFFSET");
  if (off) {
    PetscReal o = 1;
    AbqCheck(rd, ParseReal(off, (PetscInt)strlen(off), &o) && o == 0, rd->kwsrc, "OFFSET=%s: shell offsets are not supported", off);
  }
  PetscCall(PetscMemzero(&p, sizeof(p)));
  p.type = shell ? CMS_DECK_PROP_SHELL : CMS_DECK_PROP_SOLID;
  p.id   = rd->d->nprops + 1;
  p.mid = p.mid2 = p.mid3 = -1;
  p.mat = p.mat2 = p.mat3 = -1;
  p.src                   = rd->kwsrc;
  p.bend_ratio            = 1.0;
  p.ts_t                  = 5.0 / 6.0;
  PetscCall(PetscStrncpy(p.name, elset, sizeof(p.name)));
  PetscCall(PetscStrncpy(p.card, shell ? "SHELL SECTION" : "SOLID SECTION", sizeof(p.card)));
  PetscCall(DeckAddProp(b, &p, DeckHash(DECK_HASH_INIT, &p.id, sizeof(p.id))));
  PetscCall(DeckGrow(sizeof(DeckSection), b->nsections + 1, &b->cap_sections, (void **)&b->sections));
  PetscCall(DeckGetBSet(b, elset, rd->kwsrc, PETSC_FALSE, &b->sections[b->nsections].bset));
  AbqCheck(rd, b->sections[b->nsections].bset >= 0, rd->kwsrc, "ELSET=%s is not defined", elset);
  b->sections[b->nsections].prop = rd->d->nprops - 1;
  b->sections[b->nsections].src  = rd->kwsrc;
  PetscCall(PetscStrncpy(b->sections[b->nsections].mat, mat, CMS_NAME_LEN));
  b->nsections++;
  rd->prop = rd->d->nprops - 1;
  rd->mode = shell ? ABQ_SHELL_SECTION : ABQ_SOLID_SECTION;
  PetscFunctionReturn(0);
}

static PetscErrorCode KwBoundary(AbqReader *rd)
{
  static const char *const known[] = {"OP", "TYPE", "AMPLITUDE", "FIXED", NULL};
  const char              *type = Param(rd, "TYPE");

  PetscFunctionBeginUser;
  PetscCall(CheckParams(rd, known));
  AbqCheck(rd, !type || !strcasecmp(type, "DISPLACEMENT"), rd->kwsrc, "TYPE=%s: only displacement boundary conditions are supported", type);
  rd->mode = ABQ_BOUNDARY;
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadFile(AbqReader *rd, const char path[], CmsDeckSource from);

static PetscErrorCode Keyword(AbqReader *rd)
{
  const char *k = rd->kw;

  PetscFunctionBeginUser;
  rd->ndata = 0;
  rd->mode  = ABQ_NONE;
  if (!strcmp(k, "STEP")) {
    AbqCheck(rd, !rd->in_step, rd->kwsrc, "*STEP inside a *STEP (missing *END STEP)");
    rd->in_step = PETSC_TRUE;
    rd->step    = ++rd->d->nsteps;
    rd->stepsrc = rd->kwsrc;
    PetscCall(DeckSkip(rd->b, "*STEP", rd->kwsrc));
    rd->mode = ABQ_SKIP;
    PetscFunctionReturn(0);
  }
  if (!strcmp(k, "END STEP")) {
    AbqCheck(rd, rd->in_step, rd->kwsrc, "*END STEP without *STEP");
    rd->in_step = PETSC_FALSE;
    PetscFunctionReturn(0);
  }
  if (!strcmp(k, "INCLUDE")) {
    const char *input;
    char        path[PETSC_MAX_PATH_LEN];
    static const char *const known[] = {"INPUT", NULL};
    PetscCall(CheckParams(rd, known));
    PetscCall(RequireParam(rd, "INPUT", &input));
    PetscCall(DeckIncludePath(rd->d->files[rd->kwsrc.file], input, path, sizeof(path)));
    PetscCall(ReadFile(rd, path, rd->kwsrc));
    rd->mode = ABQ_NONE;
    PetscFunctionReturn(0);
  }
  if (!strcmp(k, "BOUNDARY")) {
    PetscCall(KwBoundary(rd));
    PetscFunctionReturn(0);
  }
  for (PetscInt i = 0; refused_kw[i].name; i++) AbqCheck(rd, strcmp(k, refused_kw[i].name), rd->kwsrc, "not supported: %s", refused_kw[i].why);
  if (rd->in_step) {
    /* history data: counted; model data inside a step is an error */
    static const char *const model[] = {"NODE", "ELEMENT", "NSET", "ELSET", "MATERIAL", "ELASTIC", "DENSITY", "SOLID SECTION", "SHELL SECTION", NULL};
    for (PetscInt i = 0; model[i]; i++) AbqCheck(rd, strcmp(k, model[i]), rd->kwsrc, "model data inside *STEP %" PetscInt_FMT, rd->step);
    {
      char name[ABQ_KEY_LEN + 1];
      snprintf(name, sizeof(name), "*%s", k);
      PetscCall(DeckSkip(rd->b, name, rd->kwsrc));
    }
    rd->mode = ABQ_SKIP;
    PetscFunctionReturn(0);
  }
  if (!strcmp(k, "NODE")) PetscCall(KwNode(rd));
  else if (!strcmp(k, "ELEMENT")) PetscCall(KwElement(rd));
  else if (!strcmp(k, "NSET")) PetscCall(KwSet(rd, PETSC_FALSE));
  else if (!strcmp(k, "ELSET")) PetscCall(KwSet(rd, PETSC_TRUE));
  else if (!strcmp(k, "MATERIAL")) PetscCall(KwMaterial(rd));
  else if (!strcmp(k, "ELASTIC") || !strcmp(k, "DENSITY")) {
    const char *type = Param(rd, "TYPE");
    AbqCheck(rd, rd->mat >= 0, rd->kwsrc, "no *MATERIAL before it");
    if (k[0] == 'E') {
      static const char *const known[] = {"TYPE", "MODULI", NULL};
      PetscCall(CheckParams(rd, known));
      AbqCheck(rd, !type || !strcasecmp(type, "ISOTROPIC"), rd->kwsrc, "TYPE=%s: only isotropic elasticity is supported", type);
      AbqCheck(rd, !(rd->d->mats[rd->mat].given & 1), rd->kwsrc, "material %s has *ELASTIC twice", rd->d->mats[rd->mat].name);
      rd->mode = ABQ_ELASTIC;
    } else {
      static const char *const known[] = {NULL};
      PetscCall(CheckParams(rd, known));
      AbqCheck(rd, !(rd->d->mats[rd->mat].given & 8), rd->kwsrc, "material %s has *DENSITY twice", rd->d->mats[rd->mat].name);
      rd->mode = ABQ_DENSITY;
    }
  } else if (!strcmp(k, "SOLID SECTION")) PetscCall(KwSection(rd, PETSC_FALSE));
  else if (!strcmp(k, "SHELL SECTION")) PetscCall(KwSection(rd, PETSC_TRUE));
  else {
    char name[ABQ_KEY_LEN + 1];
    PetscBool skip = PETSC_FALSE;
    for (PetscInt i = 0; skip_model[i] && !skip; i++) skip = (PetscBool)!strcmp(k, skip_model[i]);
    AbqCheck(rd, skip, rd->kwsrc, "unknown keyword (docs/user/format-abaqus.md lists the supported ones)");
    snprintf(name, sizeof(name), "*%s", k);
    PetscCall(DeckSkip(rd->b, name, rd->kwsrc));
    rd->mode = ABQ_SKIP;
  }
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Data lines */

static uint64_t TokHash(const AbqReader *rd, PetscInt kind)
{
  uint64_t h = DeckHash(DECK_HASH_INIT, &kind, sizeof(kind));
  for (PetscInt k = 0; k < rd->ntok; k++) {
    PetscReal v = 0;
    if (ParseReal(rd->tok[k], rd->toklen[k], &v)) h = DeckHash(h, &v, sizeof(v));
    else h = DeckHash(h, rd->tok[k], (size_t)rd->toklen[k]);
  }
  return h;
}

static PetscErrorCode DataNode(AbqReader *rd, CmsDeckSource src)
{
  PetscInt  id;
  PetscReal x[3];

  PetscFunctionBeginUser;
  AbqCheck(rd, rd->ntok <= 4, src, "node line with %" PetscInt_FMT " entries (id, x, y, z; direction cosines are not supported)", rd->ntok);
  PetscCall(TokInt(rd, 0, "node number", 1, ABQ_MAX_ID, src, &id));
  for (PetscInt k = 0; k < 3; k++) PetscCall(TokReal(rd, 1 + k, "coordinate", PETSC_FALSE, 0.0, src, &x[k]));
  PetscCall(DeckAddNode(rd->b, id, x, 0, 0, 0, src, TokHash(rd, 1)));
  if (rd->set >= 0) PetscCall(DeckBSetAdd(rd->b, rd->set, PETSC_FALSE, id));
  PetscFunctionReturn(0);
}

static PetscErrorCode DataElement(AbqReader *rd, CmsDeckSource src)
{
  PetscInt nn = CmsElemNumNodes(rd->etype->type);

  PetscFunctionBeginUser;
  if (rd->nrec == 0) rd->recsrc = src;
  for (PetscInt k = 0; k < rd->ntok; k++) {
    PetscInt v;
    if (rd->toklen[k] == 0 && k == rd->ntok - 1) continue;
    AbqCheck(rd, rd->nrec < nn + 1, src, "element %" PetscInt_FMT ": more than the %" PetscInt_FMT " nodes of %s", rd->rec[0], nn, rd->etype->name);
    PetscCall(TokInt(rd, k, rd->nrec ? "node number" : "element number", 1, ABQ_MAX_ID, src, &v));
    rd->rec[rd->nrec++] = v;
  }
  if (rd->nrec == nn + 1) {
    uint64_t h = DeckHash(DECK_HASH_INIT, &rd->etype->kind, sizeof(rd->etype->kind));
    h          = DeckHash(h, rd->rec, sizeof(PetscInt) * (size_t)rd->nrec);
    PetscCall(DeckAddElem(rd->b, rd->rec[0], rd->etype->kind, rd->etype->type, -1, nn, rd->rec + 1, rd->recsrc, h, NULL));
    if (rd->set >= 0) PetscCall(DeckBSetAdd(rd->b, rd->set, PETSC_TRUE, rd->rec[0]));
    rd->nrec = 0;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode DataSet(AbqReader *rd, PetscBool elset, CmsDeckSource src)
{
  DeckBuilder *b = rd->b;

  PetscFunctionBeginUser;
  if (rd->generate) {
    PetscInt a, z, inc = 1;
    AbqCheck(rd, rd->ntok >= 2 && rd->ntok <= 3, src, "GENERATE line: first, last[, increment]");
    PetscCall(TokInt(rd, 0, "first", 1, ABQ_MAX_ID, src, &a));
    PetscCall(TokInt(rd, 1, "last", 1, ABQ_MAX_ID, src, &z));
    if (rd->ntok == 3 && rd->toklen[2]) PetscCall(TokInt(rd, 2, "increment", 1, ABQ_MAX_ID, src, &inc));
    AbqCheck(rd, z >= a, src, "GENERATE: last %" PetscInt_FMT " is below first %" PetscInt_FMT, z, a);
    AbqCheck(rd, (z - a) / inc < ABQ_MAX_GENERATE, src, "GENERATE: more than %d ids in one line", ABQ_MAX_GENERATE);
    for (PetscInt64 id = a; id <= z; id += inc) PetscCall(DeckBSetAdd(b, rd->set, elset, (PetscInt)id));
    PetscFunctionReturn(0);
  }
  for (PetscInt k = 0; k < rd->ntok; k++) {
    PetscInt64 v;
    if (!rd->toklen[k]) continue;
    if (ParseInt(rd->tok[k], rd->toklen[k], &v)) {
      PetscInt id;
      PetscCall(TokInt(rd, k, elset ? "element number" : "node number", 1, ABQ_MAX_ID, src, &id));
      PetscCall(DeckBSetAdd(b, rd->set, elset, id));
    } else {
      /* a set name: its members as they are now */
      char     name[CMS_NAME_LEN], t[48];
      PetscInt s;
      Printable(rd->tok[k], rd->toklen[k], t);
      AbqCheck(rd, rd->toklen[k] < CMS_NAME_LEN, src, "set name '%s' too long", t);
      memcpy(name, rd->tok[k], (size_t)rd->toklen[k]);
      name[rd->toklen[k]] = 0;
      PetscCall(DeckGetBSet(b, name, src, PETSC_FALSE, &s));
      AbqCheck(rd, s >= 0, src, "'%s' is neither a number nor a defined %s", t, elset ? "element set" : "node set");
      AbqCheck(rd, s != rd->set, src, "set %s lists itself", name);
      if (elset)
        for (PetscInt i = 0; i < b->bsets[s].ne; i++) PetscCall(DeckBSetAdd(b, rd->set, PETSC_TRUE, b->bsets[s].eid[i]));
      else
        for (PetscInt i = 0; i < b->bsets[s].nn; i++) PetscCall(DeckBSetAdd(b, rd->set, PETSC_FALSE, b->bsets[s].nid[i]));
    }
  }
  PetscFunctionReturn(0);
}

/* *BOUNDARY data: node or node set, first DOF[, last DOF[, value]], or a named type. */
static PetscErrorCode DataBoundary(AbqReader *rd, CmsDeckSource src)
{
  static const struct {
    const char *name;
    PetscInt    mask;
  } types[] = {
    {"ENCASTRE", 077 },
    {"PINNED",   07  },
    {"XSYMM",    061 },
    {"YSYMM",    052 },
    {"ZSYMM",    034 },
    {"XASYMM",   016 },
    {"YASYMM",   025 },
    {"ZASYMM",   043 },
    {NULL,       0   }
  };
  AbqBc      bc;
  PetscInt64 v;
  char       t[48];

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&bc, sizeof(bc)));
  bc.src  = src;
  bc.step = rd->step;
  AbqCheck(rd, rd->ntok >= 2 && rd->ntok <= 4, src, "expected node or node set, first DOF[, last DOF[, value]]");
  AbqCheck(rd, rd->toklen[0] > 0 && rd->toklen[0] < CMS_NAME_LEN, src, "no node or node set");
  if (ParseInt(rd->tok[0], rd->toklen[0], &v)) PetscCall(TokInt(rd, 0, "node number", 1, ABQ_MAX_ID, src, &bc.node));
  else {
    memcpy(bc.set, rd->tok[0], (size_t)rd->toklen[0]);
    bc.set[rd->toklen[0]] = 0;
  }
  Printable(rd->tok[1], rd->toklen[1], t);
  if (ParseInt(rd->tok[1], rd->toklen[1], &v)) {
    PetscInt a, z = -1;
    PetscReal val = 0;
    PetscCall(TokInt(rd, 1, "first DOF", 1, 6, src, &a));
    if (rd->ntok > 2 && rd->toklen[2]) PetscCall(TokInt(rd, 2, "last DOF", a, 6, src, &z));
    else z = a;
    PetscCall(TokReal(rd, 3, "value", PETSC_FALSE, 0.0, src, &val));
    AbqCheck(rd, val == 0, src, "value %g: prescribed non-zero displacements are not supported (supports only)", (double)val);
    for (PetscInt k = a; k <= z; k++) bc.mask |= 1 << (k - 1);
  } else {
    for (PetscInt k = 0; types[k].name; k++)
      if ((size_t)rd->toklen[1] == strlen(types[k].name) && !strncasecmp(rd->tok[1], types[k].name, (size_t)rd->toklen[1])) bc.mask = types[k].mask;
    AbqCheck(rd, bc.mask && rd->ntok == 2, src, "'%s' is neither a DOF number nor a boundary type (ENCASTRE PINNED XSYMM YSYMM ZSYMM XASYMM YASYMM ZASYMM)", t);
  }
  PetscCall(DeckGrow(sizeof(AbqBc), rd->nbcs + 1, &rd->cap_bcs, (void **)&rd->bcs));
  rd->bcs[rd->nbcs++] = bc;
  PetscFunctionReturn(0);
}

static PetscErrorCode DataLine(AbqReader *rd, const char *s, PetscInt n, CmsDeckSource src)
{
  CmsDeck *d = rd->d;

  PetscFunctionBeginUser;
  if (rd->mode == ABQ_SKIP) PetscFunctionReturn(0);
  AbqCheck(rd, rd->mode != ABQ_NONE, src, "unexpected data line");
  PetscCall(Tokenize(rd, s, n, src));
  rd->ndata++;
  switch (rd->mode) {
  case ABQ_NODE: PetscCall(DataNode(rd, src)); break;
  case ABQ_ELEMENT: PetscCall(DataElement(rd, src)); break;
  case ABQ_NSET: PetscCall(DataSet(rd, PETSC_FALSE, src)); break;
  case ABQ_ELSET: PetscCall(DataSet(rd, PETSC_TRUE, src)); break;
  case ABQ_ELASTIC: {
    CmsDeckMat *m = &d->mats[rd->mat];
    AbqCheck(rd, rd->ndata == 1, src, "more than one data line: temperature-dependent elasticity is not supported");
    AbqCheck(rd, rd->ntok >= 2 && rd->ntok <= 3, src, "expected E, nu[, temperature]");
    PetscCall(TokReal(rd, 0, "E", PETSC_TRUE, 0, src, &m->E));
    PetscCall(TokReal(rd, 1, "nu", PETSC_TRUE, 0, src, &m->nu));
    AbqCheck(rd, m->E > 0, src, "E = %g must be positive", (double)m->E);
    AbqCheck(rd, m->nu > -1 && m->nu < 0.5, src, "nu = %g must lie in (-1, 0.5)", (double)m->nu);
    m->G          = m->E / (2 * (1 + m->nu));
    m->given     |= 1 | 4;
    m->consistent = PETSC_TRUE;
  } break;
  case ABQ_DENSITY: {
    CmsDeckMat *m = &d->mats[rd->mat];
    AbqCheck(rd, rd->ndata == 1, src, "more than one data line: temperature-dependent density is not supported");
    AbqCheck(rd, rd->ntok >= 1 && rd->ntok <= 2, src, "expected rho[, temperature]");
    PetscCall(TokReal(rd, 0, "density", PETSC_TRUE, 0, src, &m->rho));
    AbqCheck(rd, m->rho >= 0, src, "density %g is negative", (double)m->rho);
    m->given |= 8;
  } break;
  case ABQ_SOLID_SECTION: {
    PetscReal t;
    AbqCheck(rd, rd->ndata == 1, src, "more than one data line");
    PetscCall(TokReal(rd, 0, "thickness", PETSC_FALSE, 0, src, &t));
  } break;
  case ABQ_SHELL_SECTION: {
    CmsDeckProp *p = &d->props[rd->prop];
    PetscReal    np;
    AbqCheck(rd, rd->ndata == 1, src, "more than one data line (layered sections are not supported)");
    PetscCall(TokReal(rd, 0, "thickness", PETSC_TRUE, 0, src, &p->t));
    AbqCheck(rd, p->t > 0, src, "thickness %g must be positive", (double)p->t);
    PetscCall(TokReal(rd, 1, "integration points", PETSC_FALSE, 5, src, &np));
  } break;
  case ABQ_BOUNDARY: PetscCall(DataBoundary(rd, src)); break;
  default: break;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadFile(AbqReader *rd, const char path[], CmsDeckSource from)
{
  char          *buf = NULL, canon[PETSC_MAX_PATH_LEN];
  size_t         len;
  PetscInt       file, line = 0;
  PetscErrorCode ierr = 0;

  PetscFunctionBeginUser;
  if (from.file >= 0) AbqCheck(rd, rd->depth < CMS_DECK_MAX_INCLUDE_DEPTH, from, "*INCLUDE nested deeper than %d levels", CMS_DECK_MAX_INCLUDE_DEPTH);
  PetscCall(DeckReadFile(rd->b, path, from, &buf, &len));
  if (!realpath(path, canon)) PetscCall(PetscStrncpy(canon, path, sizeof(canon)));
  for (PetscInt k = 0; k < rd->depth; k++)
    if (!strcmp(rd->stack[k], canon)) {
      PetscCall(PetscFree(buf));
      AbqCheck(rd, PETSC_FALSE, from, "INCLUDE cycle: %s is already being read (it includes itself through this *INCLUDE)", path);
    }
  PetscCall(PetscStrncpy(rd->stack[rd->depth++], canon, PETSC_MAX_PATH_LEN));
  ierr = DeckAddFile(rd->b, path, &file);
  {
    const char *p = buf, *end = buf + len;
    while (!ierr && p < end) {
      const char   *e = memchr(p, '\n', (size_t)(end - p)), *next, *q;
      PetscInt      n;
      CmsDeckSource src;
      if (!e) e = end;
      next = e < end ? e + 1 : end;
      line++;
      src.file = file;
      src.line = line;
      n        = (PetscInt)(e - p);
      if (n && p[n - 1] == '\r') n--;
      q = p;
      while (q < p + n && (*q == ' ' || *q == '\t')) q++;
      if (q == p + n || (p + n - q >= 2 && q[0] == '*' && q[1] == '*')) {
        p = next;
        continue;
      }
      if (*q == '*') {
        /* a keyword line, joined with its continuations (lines ending in a comma) */
        PetscInt k = 0, m = (PetscInt)(p + n - q);
        ierr = FinishElementRecord(rd);
        if (ierr) break;
        rd->kwsrc = src;
        for (;;) {
          ierr = DeckGrow(1, (PetscInt64)k + m + 2, &rd->cap_kwline, (void **)&rd->kwline);
          if (ierr) break;
          memcpy(rd->kwline + k, q, (size_t)m);
          k += m;
          while (k > 0 && (rd->kwline[k - 1] == ' ' || rd->kwline[k - 1] == '\t')) k--;
          if (!(k > 0 && rd->kwline[k - 1] == ',') || next >= end) break;
          p = next;
          e = memchr(p, '\n', (size_t)(end - p));
          if (!e) e = end;
          next = e < end ? e + 1 : end;
          line++;
          q = p;
          m = (PetscInt)(e - p);
          if (m && p[m - 1] == '\r') m--;
        }
        if (!ierr) ierr = ParseKeyword(rd, rd->kwline, k);
        if (!ierr) ierr = Keyword(rd);
      } else ierr = DataLine(rd, p, n, src);
      p = next;
    }
    if (!ierr && from.file < 0) ierr = FinishElementRecord(rd);
  }
  rd->depth--;
  PetscCall(PetscFree(buf));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------
   Finishing: materials, sections, boundary conditions */

static PetscErrorCode ResolveSections(AbqReader *rd)
{
  DeckBuilder *b = rd->b;
  CmsDeck     *d = rd->d;

  PetscFunctionBeginUser;
  for (PetscInt m = 0; m < d->nmats; m++) {
    CmsDeckMat *mt = &d->mats[m];
    DeckCheck(b, mt->given & 1, mt->src, "*MATERIAL %s: no *ELASTIC", mt->name);
    DeckCheck(b, mt->given & 8, mt->src, "*MATERIAL %s: no *DENSITY (flexcms needs the mass)", mt->name);
    mt->given &= 7;
  }
  for (PetscInt s = 0; s < b->nsections; s++) {
    DeckSection *sec = &b->sections[s];
    CmsDeckProp *p   = &d->props[sec->prop];
    DeckBSet    *set = &b->bsets[sec->bset];
    for (PetscInt m = 0; m < d->nmats && p->mid < 0; m++)
      if (!strcasecmp(d->mats[m].name, sec->mat)) p->mid = d->mats[m].id;
    DeckCheck(b, p->mid > 0, sec->src, "*%s, ELSET=%s: MATERIAL=%s is not defined", p->card, p->name, sec->mat);
    DeckCheck(b, set->ne > 0, sec->src, "*%s: ELSET=%s has no elements", p->card, p->name);
    for (PetscInt i = 0; i < set->ne; i++) {
      PetscInt e;
      PetscCall(CmsDeckFindElem(d, set->eid[i], &e));
      DeckCheck(b, e >= 0, sec->src, "*%s, ELSET=%s: element %" PetscInt_FMT " is not defined", p->card, p->name, set->eid[i]);
      if (d->elem_prop[e] >= 0 && d->elem_prop[e] != p->id) {
        const CmsDeckProp *q = &d->props[d->elem_prop[e] - 1];
        DeckCheck(b, PETSC_FALSE, sec->src, "*%s, ELSET=%s: element %" PetscInt_FMT " already has a section (*%s, ELSET=%s at %s:%" PetscInt_FMT ")", p->card, p->name, set->eid[i], q->card, q->name, d->files[q->src.file], q->src.line);
      }
      d->elem_prop[e] = p->id;
    }
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ResolveBoundaries(AbqReader *rd)
{
  DeckBuilder *b = rd->b;
  CmsDeck     *d = rd->d;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < rd->nbcs; i++) {
    AbqBc *bc = &rd->bcs[i];
    if (!bc->set[0]) {
      PetscInt idx;
      PetscCall(CmsDeckFindNode(d, bc->node, &idx));
      DeckCheck(b, idx >= 0, bc->src, "*BOUNDARY: node %" PetscInt_FMT " is not defined", bc->node);
      PetscCall(DeckAddSpc(b, 0, bc->step, idx, bc->mask, bc->src));
    } else {
      PetscInt s;
      PetscCall(CmsDeckFindSet(d, bc->set, &s));
      DeckCheck(b, s >= 0 && d->sets[s].nnodes > 0, bc->src, "*BOUNDARY: %s is neither a node number nor a node set with nodes", bc->set);
      for (PetscInt k = 0; k < d->sets[s].nnodes; k++) PetscCall(DeckAddSpc(b, 0, bc->step, d->sets[s].nodes[k], bc->mask, bc->src));
    }
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode AbaqusRead(AbqReader *rd, const char path[])
{
  DeckBuilder  *b    = rd->b;
  CmsDeckSource none = {-1, 0};

  PetscFunctionBeginUser;
  PetscCall(ReadFile(rd, path, none));
  DeckCheck(b, !rd->in_step, rd->stepsrc, "*STEP %" PetscInt_FMT " has no *END STEP", rd->step);
  PetscCall(DeckFinishIds(b));
  PetscCall(PetscMalloc1(9 * (size_t)rd->d->nnodes, &rd->d->node_T));
  for (PetscInt i = 0; i < rd->d->nnodes; i++)
    for (PetscInt k = 0; k < 9; k++) rd->d->node_T[9 * i + k] = (k % 4 == 0) ? 1.0 : 0.0;
  PetscCall(ResolveSections(rd));
  PetscCall(DeckFinishRefs(b));
  PetscCall(DeckFinishSets(b));
  PetscCall(ResolveBoundaries(rd));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsDeckLoadAbaqus(const char path[], CmsDeck *deck)
{
  DeckBuilder    b;
  AbqReader      rd;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCheck(path && deck, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "CmsDeckLoadAbaqus: NULL argument");
  PetscCall(DeckBuilderBegin(deck, CMS_DECK_ABAQUS, &b));
  PetscCall(PetscMemzero(&rd, sizeof(rd)));
  rd.b           = &b;
  rd.d           = deck;
  rd.mat         = -1;
  rd.prop        = -1;
  rd.set         = -1;
  rd.mode        = ABQ_NONE;
  PetscCall(PetscStrncpy(rd.kw, "(start)", sizeof(rd.kw)));
  ierr = AbaqusRead(&rd, path);
  PetscCall(PetscFree(rd.bcs));
  PetscCall(PetscFree(rd.kwline));
  PetscCall(DeckBuilderDestroy(&b));
  if (ierr) PetscCall(CmsDeckDestroy(deck));
  PetscCall(ierr);
  PetscCall(PetscInfo(NULL, "%s: %" PetscInt_FMT " nodes, %" PetscInt_FMT " elements\n", path, deck->nnodes, deck->nelems));
  PetscFunctionReturn(0);
}
