"""Person crops and training augmentation (numpy + OpenCV only, no torch)."""
