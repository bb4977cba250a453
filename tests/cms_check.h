#pragma once
/* CHECK(cond, fmt, ...) of the serial C unit tests: a failed condition is counted in nfail and
   printed with its file and line. */
#include <petscsys.h>

static int nfail = 0;

#define CHECK(cond, ...) \
  do { \
    if (!(cond)) { \
      nfail++; \
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "FAIL %s:%d: ", __FILE__, __LINE__)); \
      PetscCall(PetscPrintf(PETSC_COMM_SELF, __VA_ARGS__)); \
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "\n")); \
    } \
  } while (0)
