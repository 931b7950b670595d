"""Package data: the sample field boundary (GeoJSON and KML)."""
