/** A campaign's lineage (the campaign it was branched or handed off from, those made from it)
 * and its housekeeping: rename, notes, tags, archive, add to (or take out of) a study. */
import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { useState, type FormEvent } from "react";
import { Link } from "react-router-dom";
import { api, unwrap } from "../api/client";
import { useStudies } from "../api/queries";
import { queryKeys } from "../api/queryKeys";
import type { Campaign } from "../api/types";
import { can, useSession } from "../auth";
import { problem } from "./forms";

const KIND = { branch: "branch", handoff: "hand-off" } as const;

export function Lineage({ campaign }: { campaign: Campaign }) {
  const lineage = useQuery({
    queryKey: queryKeys.lineage(campaign.id),
    queryFn: async () => unwrap(await api.GET("/api/campaigns/{campaign_id}/lineage", { params: { path: { campaign_id: campaign.id } } })),
    staleTime: 0, // a branch made since the page was last open
    refetchOnMount: "always",
  });
  const l = lineage.data;
  if (!l || (!l.parent && l.children.length === 0)) return null;
  return (
    <div className="muted" data-testid="lineage">
      {l.parent && (
        <span data-testid="lineage-parent">
          {KIND[l.parent.kind]} of <Link to={`/campaigns/${l.parent.id}`}>#{l.parent.id} {l.parent.name}</Link>
        </span>
      )}
      {l.parent && l.children.length > 0 && " · "}
      {l.children.length > 0 && (
        <span data-testid="lineage-children">
          made from it:{" "}
          {l.children.map((c, k) => (
            <span key={c.id}>
              {k > 0 && ", "}
              <Link to={`/campaigns/${c.id}`}>#{c.id} {c.name}</Link> ({KIND[c.kind]})
            </span>
          ))}
        </span>
      )}
    </div>
  );
}

export function CampaignEdit({ campaign }: { campaign: Campaign }) {
  const { me } = useSession();
  const client = useQueryClient();
  const [name, setName] = useState(campaign.name);
  const [notes, setNotes] = useState(campaign.notes);
  const [tags, setTags] = useState(campaign.tags.join(", "));
  const [message, setMessage] = useState<{ text: string; ok: boolean } | null>(null);
  const save = useMutation({
    mutationFn: async (body: { name?: string; notes?: string; tags?: string[]; archived?: boolean; study_id?: number | null }) =>
      unwrap(await api.PATCH("/api/campaigns/{campaign_id}", { params: { path: { campaign_id: campaign.id } }, body })),
    onSuccess: (saved) => {
      setMessage({ ok: true, text: saved.archived_at ? "Archived: hidden from the list, kept." : "Saved." });
      void client.invalidateQueries({ queryKey: queryKeys.campaign(campaign.id) });
      void client.invalidateQueries({ queryKey: queryKeys.campaigns }); // the list, and the studies under it
    },
    onError: (error) => setMessage({ ok: false, text: problem(error) }),
  });
  const studies = useStudies();
  if (!can.steer(me?.role)) return null;
  const tagList = tags.split(",").map((t) => t.trim()).filter(Boolean);
  function submit(event: FormEvent) {
    event.preventDefault();
    save.mutate({ name: name.trim(), notes, tags: tagList });
  }
  return (
    <details className="card campaign-edit" data-testid="campaign-edit">
      <summary>Name, notes, tags, archive</summary>
      <form onSubmit={submit} aria-label="Edit the campaign">
        <div className="form-grid">
          <label>Name<input name="campaign-name" value={name} onChange={(e) => setName(e.target.value)} /></label>
          <label>Tags <span className="hint">(comma-separated)</span><input name="campaign-tags" value={tags} onChange={(e) => setTags(e.target.value)} /></label>
          <label>
            Study <span className="hint">(saved at once)</span>
            <select name="campaign-study" value={campaign.study_id ?? ""} onChange={(e) => save.mutate({ study_id: e.target.value === "" ? null : Number(e.target.value) })}>
              <option value="">in no study</option>
              {(studies.data ?? []).map((st) => <option key={st.id} value={st.id}>#{st.id} {st.name}</option>)}
            </select>
          </label>
        </div>
        <label>Notes<textarea name="campaign-notes" rows={3} value={notes} onChange={(e) => setNotes(e.target.value)} /></label>
        <div className="form-actions" style={{ marginTop: "0.75rem" }}>
          <button type="submit" className="primary" disabled={save.isPending}>Save</button>
          <button type="button" disabled={save.isPending} onClick={() => save.mutate({ archived: !campaign.archived_at })}>
            {campaign.archived_at ? "Bring back to the list" : "Archive"}
          </button>
          {message && <span role={message.ok ? "status" : "alert"} className={message.ok ? "" : "field-error"}>{message.text}</span>}
        </div>
      </form>
    </details>
  );
}
