"""Physical loads evaluated on the nodes: wellbore contact and friction, bows, eccentricity."""
