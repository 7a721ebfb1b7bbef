"""``Contacts``, the scene's answer to a contact query: defined with the contact manifolds
(``hidex.contact.types``), below the scene, and named here too where the scene's users look for it."""

from hidex.contact.types import Contacts

__all__ = ["Contacts"]
