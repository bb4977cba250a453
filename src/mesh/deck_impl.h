#pragma once
/* Shared machinery of the deck readers (src/mesh/nastran.c, src/mesh/abaqus.c): the deck under
   construction, growth of its arrays, error messages with file and line, skipped-card counts,
   and the finishing passes (duplicates, cross-references, Gmsh node order, sets) in deck.c. */
#include <stdarg.h>
#include <stdint.h>
#include "cms_deck.h"

#define DECK_MSG_LEN (2 * PETSC_MAX_PATH_LEN + 512)

/* A named set while it is being read: member ids (nodes, elements) before resolution. */
typedef struct {
  char          name[CMS_NAME_LEN];
  PetscInt      nn, cap_n, ne, cap_e;
  PetscInt     *nid, *eid;
  CmsDeckSource src;
} DeckBSet;

/* Abaqus section assignment: an element set (by builder-set index) to a property. */
typedef struct {
  PetscInt      bset, prop;
  char          mat[CMS_NAME_LEN]; /* material name */
  CmsDeckSource src;
} DeckSection;

/* Node and element lists of a set being finished. */
typedef struct {
  PetscInt  nn, cap_n, ne, cap_e;
  PetscInt *n, *e;
} DeckSetLists;

typedef struct {
  CmsDeck *deck;
  PetscInt cap_files, cap_nodes, cap_elems, cap_enodes, cap_beams, cap_props, cap_mats, cap_masses, cap_rbe2, cap_rbe3, cap_spcs, cap_asets, cap_coords, cap_skips;
  /* content hashes of the entities (identical duplicates are ignored, others are errors) */
  uint64_t *h_node, *h_elem, *h_prop, *h_mat, *h_coord, *h_mass, *h_rbe2, *h_rbe3;
  /* sorted lookups built by DeckFinishIds */
  PetscInt *prop_by_id, *mat_by_id, *coord_by_id;
  /* sets being read (Abaqus *NSET and *ELSET, Nastran SET1, SPCADD through spcadd) */
  PetscInt  nbsets, cap_bsets;
  DeckBSet *bsets;
  PetscInt     nsections, cap_sections;
  DeckSection *sections;
  /* Nastran SPCADD: (sid, member sid, src) triples */
  PetscInt       nspcadd, cap_spcadd;
  PetscInt      *spcadd; /* [nspcadd][2] */
  CmsDeckSource *spcadd_src;
  /* Nastran BAROR / BEAMOR defaults for blank CBAR / CBEAM fields */
  PetscBool has_baror[2];
  PetscInt  baror_pid[2], baror_g0[2];
  PetscReal baror_v[2][3];
  char      baror_offt[2][4];
  /* beams: the OFFT / orientation as read (resolved by the reader) */
  char (*beam_offt)[4];
  PetscInt  cap_beam_offt;
  /* scratch of the finishing passes, released with the builder (also after an error) */
  DeckSetLists lists;
  PetscInt    *fin_a, *fin_b;
  char         msg[DECK_MSG_LEN];
} DeckBuilder;

/* Format "<file>:<line>: " + message into b->msg (src.file < 0: no position). */
void DeckFormat(DeckBuilder *b, CmsDeckSource src, const char *fmt, ...) PETSC_ATTRIBUTE_FORMAT(3, 4);

/* PetscCheck() with "<file>:<line>: " prepended; always PETSC_ERR_USER_INPUT. */
#define DeckCheck(b, cond, src, ...) \
  do { \
    if (PetscUnlikely(!(cond))) { \
      DeckFormat((b), (src), __VA_ARGS__); \
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s", (b)->msg); \
    } \
  } while (0)

/* Raise the error formatted in b->msg (PETSC_ERR_USER_INPUT); returns its code. */
PetscErrorCode DeckFail(DeckBuilder *b);

/* Grow *ptr (elements of elem_size bytes, capacity *cap) to hold need elements. */
PetscErrorCode DeckGrow(size_t elem_size, PetscInt64 need, PetscInt *cap, void **ptr);

/* Read a whole file into buf (NUL-terminated; *len bytes). Errors name `from` (the including
   file and line) when it is given. */
PetscErrorCode DeckReadFile(DeckBuilder *b, const char path[], CmsDeckSource from, char **buf, size_t *len);
/* Add a file name to deck->files; *index its index. */
PetscErrorCode DeckAddFile(DeckBuilder *b, const char path[], PetscInt *index);
/* The path of an included file: `name` relative to the directory of `parent` (unless absolute). */
PetscErrorCode DeckIncludePath(const char parent[], const char name[], char out[], size_t len);

/* Count one skipped card or keyword. */
PetscErrorCode DeckSkip(DeckBuilder *b, const char name[], CmsDeckSource src);

/* Append entities; ids and references are file ids until DeckFinish*. */
PetscErrorCode DeckAddNode(DeckBuilder *b, PetscInt id, const PetscReal x[3], PetscInt cp, PetscInt cd, PetscInt ps, CmsDeckSource src, uint64_t hash);
PetscErrorCode DeckAddElem(DeckBuilder *b, PetscInt id, CmsDeckElemKind kind, CmsElemType type, PetscInt pid, PetscInt n, const PetscInt node_ids[], CmsDeckSource src, uint64_t hash, PetscInt *index);
PetscErrorCode DeckAddBeam(DeckBuilder *b, PetscInt elem, const PetscReal v[3], PetscInt g0_id, const char offt[4]);
PetscErrorCode DeckAddProp(DeckBuilder *b, const CmsDeckProp *p, uint64_t hash);
PetscErrorCode DeckAddMat(DeckBuilder *b, const CmsDeckMat *m, uint64_t hash);
PetscErrorCode DeckAddCoord(DeckBuilder *b, const CmsDeckCoord *c, uint64_t hash);
PetscErrorCode DeckAddMass(DeckBuilder *b, const CmsDeckMass *m, uint64_t hash);
/* dep / nodes arrays are taken over (PetscMalloc1'd by the caller). */
PetscErrorCode DeckAddRbe2(DeckBuilder *b, const CmsDeckRbe2 *r, uint64_t hash);
PetscErrorCode DeckAddRbe3(DeckBuilder *b, const CmsDeckRbe3 *r, uint64_t hash);
PetscErrorCode DeckAddSpc(DeckBuilder *b, PetscInt sid, PetscInt step, PetscInt node_id, PetscInt mask, CmsDeckSource src);
PetscErrorCode DeckAddAset(DeckBuilder *b, PetscInt node_id, PetscInt mask, CmsDeckSource src);
/* A builder set by name (created when new; *created tells). */
PetscErrorCode DeckGetBSet(DeckBuilder *b, const char name[], CmsDeckSource src, PetscBool create, PetscInt *index);
PetscErrorCode DeckBSetAdd(DeckBuilder *b, PetscInt set, PetscBool elems, PetscInt id);

/* Decimal text [+-]digits[.digits][(eEdD)[+-]digits] to the nearest double, where that needs no
   strtod; PETSC_FALSE: not of that form or not covered (use strtod). */
PetscBool DeckFastReal(const char *s, PetscInt n, PetscReal *v);
/* 64-bit FNV-1a-like hash of bytes (8 at a time), chained from h. */
uint64_t DeckHash(uint64_t h, const void *data, size_t n);
#define DECK_HASH_INIT 14695981039346656037ULL
/* One 64-bit word into the hash (as DeckHash does with 8 bytes). */
static inline uint64_t DeckHashWord(uint64_t h, uint64_t w)
{
  h ^= w;
  h *= 1099511628211ULL;
  return h ^ (h >> 32);
}

/* Finishing passes, in this order. */
/* Identical duplicates removed, conflicting ones refused; sorted lookups; Nastran EIDs unique
   across elements, CONM2, RBE2 and RBE3. */
/* An empty deck of the format with Nastran's defaults (no COUPMASS, WTMASS 1, no case-control SPC) and its builder. */
PetscErrorCode DeckBuilderBegin(CmsDeck *deck, CmsDeckFormat format, DeckBuilder *b);
PetscErrorCode DeckFinishIds(DeckBuilder *b);
/* Node ids -> indices everywhere, element node order -> Gmsh (mirrored when inverted),
   property and material references, element/property type agreement. Needs node_x in basic. */
PetscErrorCode DeckFinishRefs(DeckBuilder *b);
/* Sets (implied and named), sorted by name. */
PetscErrorCode DeckFinishSets(DeckBuilder *b);
PetscErrorCode DeckBuilderDestroy(DeckBuilder *b);

/* Component mask from a Nastran component string of digits 1..6 ("123456"; 0 only when
   allow_zero). */
PetscBool DeckComponents(const char *s, size_t n, PetscBool allow_zero, PetscInt *mask);
