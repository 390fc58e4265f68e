// A folder that has no layer.
