"""The scene: contact manifolds between the object and its environment, and robot-body collision queries."""

from hidex.scene.scene import Scene, default_touch_distance
from hidex.scene.types import Contacts

__all__ = ["Contacts", "Scene", "default_touch_distance"]
