# Tests of the run infrastructure, scenes and verification references.
