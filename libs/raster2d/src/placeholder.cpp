// (replaced by the raster2d sources)
