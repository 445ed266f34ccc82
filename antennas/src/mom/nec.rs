//! NEC-2 decks (being written).
