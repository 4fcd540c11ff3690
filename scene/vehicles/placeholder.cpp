namespace hcsl::scene::vehicles {}
