//! Any text through the NEC-2 card-deck reader: Ok or Err, never a panic; a deck it accepts
//! lists its pattern directions and writes back to a deck that reads as the same.
#![no_main]
use antennas::mom::nec::{parse_deck, write_deck};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let file = std::path::Path::new("fuzz.nec");
        if let Ok(deck) = parse_deck(text, file) {
            for p in deck.patterns.iter().filter(|p| p.count() <= 100_000) {
                assert_eq!(p.directions().len(), p.count());
            }
            let written = write_deck(&deck);
            let again = parse_deck(&written, file);
            assert!(
                matches!(&again, Ok(d) if *d == deck),
                "write_deck does not read back as the same deck:\n{written}\n{again:?}"
            );
        }
    }
});
