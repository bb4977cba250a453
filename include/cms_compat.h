#pragma once
/* Compatibility with PETSc/SLEPc 3.18 (Debian 12). */
#include <petscsys.h>

#if PETSC_VERSION_LT(3, 19, 0)
  #ifndef PETSC_SUCCESS
    #define PETSC_SUCCESS ((PetscErrorCode)0)
  #endif
#endif
