//! GeoParquet: the writer's recomputed bbox (one `geo` key), and `refresh_geo` plans.
