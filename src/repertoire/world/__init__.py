"""Where robots live: occupancy-grid worlds, built-in maps and the simulated Pioneer 3DX."""
