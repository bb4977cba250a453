# Beam element and point mass (src/elements/beam.c): rigid modes, rigid-body inertia, cantilever
# statics, Euler-Bernoulli and Timoshenko frequencies, error paths.
cms_c_test(NAME test_beam_element SOURCES test_beam_element.c NP 1)
