# nn tests (owned by the nn work)
