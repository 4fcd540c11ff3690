namespace hcsl::scene::vehicles {}  // build placeholder (lead)
