//! The two teams of a match.

/// The two teams of a match, by their colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Team {
    /// The blue team.
    Blue,
    /// The yellow team.
    Yellow,
}

impl Team {
    /// Both teams, blue first.
    pub const BOTH: [Team; 2] = [Team::Blue, Team::Yellow];

    /// The other team.
    pub fn opponent(self) -> Team {
        match self {
            Team::Blue => Team::Yellow,
            Team::Yellow => Team::Blue,
        }
    }

    /// `"blue"` or `"yellow"`.
    pub fn name(self) -> &'static str {
        match self {
            Team::Blue => "blue",
            Team::Yellow => "yellow",
        }
    }
}

impl std::fmt::Display for Team {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opponent_is_an_involution() {
        for t in Team::BOTH {
            assert_ne!(t.opponent(), t);
            assert_eq!(t.opponent().opponent(), t);
        }
        assert_eq!(Team::Yellow.to_string(), "yellow");
    }
}
