/**
 * A page's view (filters, sort) kept in its URL's query string, and rendered from local state:
 * react-router applies a navigation in a transition, so an input controlled by the URL alone
 * would show its old value until that lands (a checkbox that springs back, typed characters
 * lost). Each change sets both (the URL replaced, not pushed); a URL changed from outside (back,
 * a link) is read again.
 */
import { useEffect, useRef, useState } from "react";
import { useSearchParams } from "react-router-dom";

export function useUrlView<T>(read: (params: URLSearchParams) => T, write: (view: T) => Record<string, string>): [T, (view: T) => void] {
  const [params, setParams] = useSearchParams();
  const [view, setView] = useState(() => read(params));
  const key = params.toString();
  const written = useRef(key);
  useEffect(() => {
    if (key === written.current) return;
    written.current = key;
    setView(read(new URLSearchParams(key)));
  }, [key, read]);
  const update = (next: T) => {
    const query = new URLSearchParams(write(next));
    written.current = query.toString();
    setView(next);
    setParams(query, { replace: true });
  };
  return [view, update];
}
