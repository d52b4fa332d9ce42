# sandbridge_spf: Darcy flow through the DEM zone (thesis chapter 3). Eigen; never deal.II.
