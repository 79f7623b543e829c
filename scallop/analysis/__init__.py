"""What runs report (metrics), the paper's claims, Lie brackets and accessibility ranks."""
