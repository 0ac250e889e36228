laser: {rays_per_row: 1e6}
