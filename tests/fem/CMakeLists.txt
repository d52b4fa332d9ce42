# FEM tests (link sandbridge_fem only).
