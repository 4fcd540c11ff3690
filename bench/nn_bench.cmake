# nn benches
