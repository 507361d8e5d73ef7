differences: []
