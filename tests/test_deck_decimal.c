/* The deck readers' decimal conversion (DeckFastReal, src/mesh/deck.c) against the C library's
   correctly rounded strtod: bit for bit on random decimals of 1 to 19 significant digits with
   exponents from -40 to 40, written in the forms decks use (fixed point, E/D exponents, signs,
   leading and trailing zeros), on midpoint cases between two doubles (2^53 + 1 and its
   neighbours, 17-digit halfway values), and on texts it must refuse (left to strtod). */
#include <float.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <petscsys.h>
#include "../src/mesh/deck_impl.h"

static uint64_t state = 88172645463325252ULL;
static uint64_t Rand(void)
{
  state ^= state << 13;
  state ^= state >> 7;
  state ^= state << 17;
  return state;
}

/* s[0..n) against strtod: *handled when DeckFastReal took it; *bad when it differs. */
static void Check(const char *s, PetscInt *handled, PetscInt *bad)
{
  PetscReal v;
  char      buf[96], *end;
  double    ref;
  size_t    n = strlen(s);

  if (!DeckFastReal(s, (PetscInt)n, &v)) return;
  (*handled)++;
  for (size_t i = 0; i <= n; i++) buf[i] = (s[i] == 'd' || s[i] == 'D') ? 'e' : s[i];
  ref = strtod(buf, &end);
  if (*end || memcmp(&ref, &v, sizeof(double))) {
    (*bad)++;
    if (*bad < 10) printf("  MISMATCH %s: fast %.17g, strtod %.17g\n", s, (double)v, ref);
  }
}

int main(int argc, char **argv)
{
  PetscInt handled = 0, bad = 0, total = 0, refused_ok = 0;
  char     s[96];

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  for (PetscInt t = 0; t < 2000000; t++) {
    int  nd = 1 + (int)(Rand() % 19), pt = (int)(Rand() % (nd + 2)) - 1, ex = (int)(Rand() % 81) - 40, form = (int)(Rand() % 4), k = 0;
    char digits[24];
    for (int i = 0; i < nd; i++) digits[i] = (char)('0' + Rand() % 10);
    if (Rand() % 3 == 0) s[k++] = (Rand() % 2) ? '-' : '+';
    for (int i = 0; i < nd; i++) {
      if (i == pt) s[k++] = '.';
      s[k++] = digits[i];
    }
    if (pt < 0 || pt >= nd) s[k++] = '.';
    if (form) k += sprintf(s + k, "%c%d", "xEeD"[form], ex);
    s[k] = 0;
    total++;
    Check(s, &handled, &bad);
  }
  /* doubles printed with 17 digits (the Abaqus writers' form) and the shortest form */
  for (PetscInt t = 0; t < 500000; t++) {
    uint64_t u = Rand();
    double   d;
    u = (u & 0x800FFFFFFFFFFFFFULL) | ((uint64_t)(1023 - 40 + Rand() % 80) << 52);
    memcpy(&d, &u, 8);
    snprintf(s, sizeof(s), "%.16e", d);
    total++;
    Check(s, &handled, &bad);
    snprintf(s, sizeof(s), "%.17g", d);
    total++;
    Check(s, &handled, &bad);
  }
  /* midpoints between neighbouring doubles: 2^53 + 1, and x + ulp/2 written exactly (17+ digits) */
  {
    const char *mid[] = {"9007199254740993", "9007199254740993.0", "9007199254740995", "9007199254740994.9999", "4503599627370497.5", "1.00000000000000011102230246251565404236316680908203125",
                         "0.1000000000000000055511151231257827", "2.2250738585072011e-308", "1.7976931348623157e308", "4.9e-324", "1e-400", "1e400"};
    for (size_t i = 0; i < sizeof(mid) / sizeof(mid[0]); i++) {
      total++;
      Check(mid[i], &handled, &bad);
    }
  }
  /* texts that are not decimals are refused */
  {
    const char *no[] = {"", "+", "-", ".", "e5", "1e", "1e+", "1.2.3", "1x", "--1", "1e5.0", "0x10", "inf", "nan", "1,0"};
    for (size_t i = 0; i < sizeof(no) / sizeof(no[0]); i++) {
      PetscReal v;
      if (!DeckFastReal(no[i], (PetscInt)strlen(no[i]), &v)) refused_ok++;
      else printf("  ACCEPTED '%s' as %g\n", no[i], (double)v);
    }
    if (refused_ok != (PetscInt)(sizeof(no) / sizeof(no[0]))) bad++;
  }
  printf("decimal conversion: %" PetscInt_FMT " texts, %" PetscInt_FMT " converted without strtod, %" PetscInt_FMT " differ from strtod, %" PetscInt_FMT " non-decimals refused\n", total, handled, bad, refused_ok);
  printf("%s\n", bad == 0 && handled > total / 2 ? "PASS" : "FAIL");
  PetscCall(PetscFinalize());
  return bad == 0 && handled > total / 2 ? 0 : 1;
}
