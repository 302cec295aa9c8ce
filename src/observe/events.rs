//! The log of topology events that change which cells adhere: attachment of
//! two free surfaces, detachment of a shared boundary, neighbour exchange at
//! a junction. Remeshing (splits and collapses inside one boundary) is not an
//! event here; its counts are in `RemeshStats`.
//!
//! The systems that make an event push it with [`EventLog::push`]; the run
//! writes the log as `events.csv`, counts it in `summary.json` and
//! `system.csv`, and expectations read the counts.

use bevy_ecs::prelude::*;
use serde::Serialize;

/// What a topology event did.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// Two free surfaces closer than the attachment distance became one
    /// shared boundary.
    Attachment,
    /// The whole common boundary of two cells, shorter than the detachment
    /// length, split into two free surfaces.
    Detachment,
    /// A junction of four or more boundaries resolved into three-way
    /// junctions joined by a new shared segment.
    NeighbourExchange,
}

impl EventKind {
    /// The name written in `events.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Attachment => "attachment",
            Self::Detachment => "detachment",
            Self::NeighbourExchange => "neighbour_exchange",
        }
    }
}

/// One topology event.
#[derive(Clone, Debug, PartialEq)]
pub struct TopologyEvent {
    /// Simulated time at the end of the step that made it.
    pub t: f64,
    /// That step's number.
    pub step: u64,
    /// What happened.
    pub kind: EventKind,
    /// Stable ids of the cells involved, ascending.
    pub cells: Vec<u32>,
    /// Stable ids of the nodes involved (made, merged or split), ascending.
    pub nodes: Vec<u32>,
}

/// How many events of each kind happened.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct EventCounts {
    /// Attachments.
    pub attachments: u64,
    /// Detachments.
    pub detachments: u64,
    /// Neighbour exchanges.
    pub neighbour_exchanges: u64,
}

impl EventCounts {
    /// The count of events of `kind`.
    pub fn of(&self, kind: EventKind) -> u64 {
        match kind {
            EventKind::Attachment => self.attachments,
            EventKind::Detachment => self.detachments,
            EventKind::NeighbourExchange => self.neighbour_exchanges,
        }
    }

    fn count(&mut self, kind: EventKind) {
        match kind {
            EventKind::Attachment => self.attachments += 1,
            EventKind::Detachment => self.detachments += 1,
            EventKind::NeighbourExchange => self.neighbour_exchanges += 1,
        }
    }
}

/// Every topology event of a run, in the order they happened.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct EventLog {
    events: Vec<TopologyEvent>,
    counts: EventCounts,
}

impl EventLog {
    /// Appends `event` (its cell and node ids are sorted).
    pub fn push(&mut self, mut event: TopologyEvent) {
        event.cells.sort_unstable();
        event.nodes.sort_unstable();
        self.counts.count(event.kind);
        self.events.push(event);
    }

    /// The events so far.
    pub fn events(&self) -> &[TopologyEvent] {
        &self.events
    }

    /// The counts so far.
    pub fn counts(&self) -> EventCounts {
        self.counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_counts_each_kind_and_sorts_the_ids() {
        let mut log = EventLog::default();
        let event = |kind, cells: Vec<u32>| TopologyEvent {
            t: 1.0,
            step: 10,
            kind,
            cells,
            nodes: vec![9, 3],
        };
        log.push(event(EventKind::Attachment, vec![4, 2]));
        log.push(event(EventKind::NeighbourExchange, vec![1, 0, 3, 2]));
        log.push(event(EventKind::Attachment, vec![5, 1]));
        let counts = log.counts();
        assert_eq!(counts.of(EventKind::Attachment), 2);
        assert_eq!(counts.of(EventKind::Detachment), 0);
        assert_eq!(counts.of(EventKind::NeighbourExchange), 1);
        assert_eq!(log.events()[0].cells, vec![2, 4]);
        assert_eq!(log.events()[0].nodes, vec![3, 9]);
        assert_eq!(log.events().len(), 3);
    }
}
