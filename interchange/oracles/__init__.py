"""Engine-free reference answers: the finite-element shaft (:mod:`.beam_fe`), the club as a
finite-element cantilever (:mod:`.club_beam`), closed forms of uniform beams
(:mod:`.closed_form`), the answers the conformance scenarios are judged against
(:mod:`.club_answers`) and the impulse–momentum balance of a driven club (:mod:`.momentum`).
Oracles consume the club's description; the club model never imports from here."""
