#pragma once
/* Private to src/solvers: the vertex-graph ordering's entry point for the direct MUMPS interface
   (vertex_order.c, called from mumps.c). */
#include <dmumps_c.h>
#include "flexcms.h"

PetscErrorCode CmsVertexPermutation(const char prefix[], PetscInt N, PetscInt nblk, const MUMPS_INT bptr[], PetscInt ne, const MUMPS_INT ei[], const MUMPS_INT ej[], const MUMPS_INT bend[], PetscInt nanc, MUMPS_INT perm_in[], PetscInt *nvert);
