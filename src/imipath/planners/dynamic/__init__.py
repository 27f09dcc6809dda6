"""Planning among moving obstacles: space-time search, the dynamic episode and its planners."""
