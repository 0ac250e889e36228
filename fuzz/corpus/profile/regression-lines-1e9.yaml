timing: {lines: 1e9}
