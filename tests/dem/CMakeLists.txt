# DEM tests (link sandbridge_dem only).
