"""Well trajectory from a survey (MD, inclination, azimuth): positions, listing, interpolation."""
