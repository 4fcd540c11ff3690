namespace hcsl::nn {}
