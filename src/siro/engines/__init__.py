"""Other engines that simulate the same robot description (the 3-D MuJoCo model)."""
