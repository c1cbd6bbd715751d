"""What the user describes: the robot, validated from TOML into frozen dataclasses."""
