#pragma once
/* Quadrature rules on the reference domains of the solid elements (private to src/elements and
   its tests). Reference domains, as in cms_element.h:
     line      [-1,1]                                   (length 2)
     triangle  {xi, eta >= 0, xi + eta <= 1}            (area 1/2)
     tet       {xi, eta, zeta >= 0, xi + eta + zeta <= 1} (volume 1/6)
     hex       [-1,1]^3                                 (volume 8)
     wedge     triangle(xi, eta) x [-1,1](zeta)          (volume 1)
   Weights sum to the reference measure; all weights are positive and all points interior. */
#include "cms_compat.h"

#define CMS_QUAD_MAX_POINTS 27

typedef struct {
  PetscInt  n;                          /* number of points */
  PetscInt  degree;                     /* total degree (simplices) or per-direction degree (tensor) integrated exactly */
  PetscReal xi[CMS_QUAD_MAX_POINTS][3]; /* reference coordinates (unused components are 0) */
  PetscReal w[CMS_QUAD_MAX_POINTS];
} CmsQuadRule;

/* Gauss-Legendre with n = 1..4 points on [-1,1] (exact to degree 2n-1); x, w have n entries. */
PetscErrorCode CmsQuadGaussLegendre(PetscInt n, PetscReal x[], PetscReal w[]);
/* Smallest tabulated triangle rule exact to total degree `degree` (1: 1 point, 2: 3 points). */
PetscErrorCode CmsQuadTriangle(PetscInt degree, CmsQuadRule *rule);
/* Smallest tabulated tetrahedron rule exact to total degree `degree`
   (1: centroid, 2: 4 points, 3..5: 14 points, positive weights). */
PetscErrorCode CmsQuadTet(PetscInt degree, CmsQuadRule *rule);
/* n x n x n Gauss-Legendre on [-1,1]^3. */
PetscErrorCode CmsQuadHex(PetscInt n, CmsQuadRule *rule);
/* Triangle rule of total degree tri_degree times n-point Gauss-Legendre in zeta. */
PetscErrorCode CmsQuadWedge(PetscInt tri_degree, PetscInt n, CmsQuadRule *rule);

/* Cube of the largest bounding-box extent of an element's nen nodes x[nen][3] (src/elements/solid.c). */
PetscReal CmsElemSizeCubed(PetscInt nen, const PetscReal x[]);
/* Ji = J^{-1} (3x3) given idet = 1 / det J (src/elements/solid.c). */
void CmsElemInverse3(const PetscReal J[3][3], PetscReal idet, PetscReal Ji[3][3]);
