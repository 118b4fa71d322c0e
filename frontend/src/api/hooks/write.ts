/** A write (a mutation) that rereads the queries it changes once it has succeeded. */
import { useMutation, useQueryClient, type QueryKey } from "@tanstack/react-query";

export function useWrite<V, T>(write: (variables: V) => Promise<T>, ...changes: QueryKey[]) {
  const client = useQueryClient();
  return useMutation({
    mutationFn: write,
    onSuccess: () => {
      for (const key of changes) void client.invalidateQueries({ queryKey: key });
    },
  });
}
