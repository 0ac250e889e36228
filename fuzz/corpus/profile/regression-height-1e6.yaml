camera: {height_px: 1e6}
