"""Engine-free reference answers: the finite-element shaft (:mod:`.beam_fe`), the club as a
finite-element cantilever (:mod:`.club_beam`) and closed forms of uniform beams
(:mod:`.closed_form`). Oracles consume the club's description; the club model never imports
from here."""
